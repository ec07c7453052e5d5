//! The contenders of a bench: a method at its settings, under a name that tells the
//! settings apart where one method runs at two.

use protrude::{MarchSettings, Method, RenderSettings};

/// The label of the reference every row's first ratio is taken to: `protruded-aux`
/// at 50 linear and 8 binary steps, the paper's setting, searching as published (from
/// the top plane, every tile drawn).
pub const REFERENCE: &str = "protruded-aux 50+8 paper";

/// The label of `protruded-aux` at 50+8 with the project's search bounds (the same
/// image as the [`REFERENCE`], fewer steps).
pub const BOUNDED: &str = "protruded-aux 50+8";

/// The name of the polygon-mesh method every row's second ratio is taken to, where
/// a method of that name exists and ran.
pub const MESH: &str = "mesh";

/// A method at its settings, timed under `label`.
#[derive(Clone, Debug)]
pub struct Contender {
    /// The row's name in every report.
    pub label: String,
    /// The method.
    pub method: Method,
    /// Its settings.
    pub settings: RenderSettings,
}

impl Contender {
    /// `method` at its default settings, labelled with its name.
    pub fn default_of(method: Method) -> Self {
        Contender { label: method.name().to_string(), method, settings: RenderSettings::default() }
    }

    /// `protruded-aux` at the paper's 50+8 steps, searching as published: the
    /// [`REFERENCE`].
    pub fn reference() -> Self {
        Contender {
            label: REFERENCE.to_string(),
            method: Method::ProtrudedAux,
            settings: RenderSettings {
                march: MarchSettings { linear_steps: 50, binary_steps: 8 },
                tile_bounds: false,
                cull_tiles: false,
                ..RenderSettings::default()
            },
        }
    }

    /// The same contender lit by `light`, labelled "LABEL lit" (or "LABEL lit, no
    /// shadows").
    pub fn lit(&self, light: protrude::Lighting) -> Self {
        let suffix = if light.shadows { "lit" } else { "lit, no shadows" };
        Contender {
            label: format!("{} {suffix}", self.label),
            method: self.method,
            settings: RenderSettings { light, ..self.settings },
        }
    }

    /// `protruded-aux` at 50+8 with the search bounds: [`BOUNDED`].
    pub fn bounded() -> Self {
        let paper = Contender::reference();
        Contender {
            label: BOUNDED.to_string(),
            settings: RenderSettings { tile_bounds: true, cull_tiles: true, ..paper.settings },
            ..paper
        }
    }
}

/// The contenders of the main table: each of `methods` at its default settings, and
/// right after `protruded-aux` (labelled with its default steps, e.g.
/// `protruded-aux 32+8`) the same at 50+8, bounded ([`BOUNDED`]) and as published
/// (the [`REFERENCE`]).
pub fn contenders(methods: &[Method]) -> Vec<Contender> {
    let mut out = Vec::new();
    for &method in methods {
        let mut contender = Contender::default_of(method);
        if method == Method::ProtrudedAux {
            let m = contender.settings.march;
            contender.label = format!("{} {}+{}", method.name(), m.linear_steps, m.binary_steps);
            out.push(contender);
            out.push(Contender::bounded());
            out.push(Contender::reference());
        } else {
            out.push(contender);
        }
    }
    out
}

/// The contenders of the heightmap-size series: the [`REFERENCE`], the same bounded,
/// `protruded-exact`, and `mesh` where it exists.
pub fn scaling_contenders() -> Vec<Contender> {
    let mut out = vec![Contender::reference(), Contender::bounded(), Contender::default_of(Method::ProtrudedExact)];
    out.extend(Method::ALL.iter().copied().filter(|m| m.name() == MESH).map(Contender::default_of));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn protruded_aux_brings_the_reference_right_after_it() {
        let labels: Vec<String> = contenders(&[Method::Texture, Method::ProtrudedAux, Method::ProtrudedExact])
            .into_iter()
            .map(|c| c.label)
            .collect();
        assert_eq!(labels, ["texture", "protruded-aux 32+8", BOUNDED, REFERENCE, "protruded-exact"]);
        let labels: Vec<String> = contenders(&[Method::Texture]).into_iter().map(|c| c.label).collect();
        assert_eq!(labels, ["texture"]);
    }

    #[test]
    fn the_scaling_series_holds_the_reference_and_the_exact_method() {
        let s = scaling_contenders();
        assert_eq!(s[0].label, REFERENCE);
        assert_eq!(s[0].settings.march, MarchSettings { linear_steps: 50, binary_steps: 8 });
        assert!(!s[0].settings.tile_bounds && s[1].settings.tile_bounds);
        assert_eq!(s[1].settings.march, s[0].settings.march);
        assert_eq!(s[2].method, Method::ProtrudedExact);
    }
}
