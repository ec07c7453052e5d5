//! The WGSL sources and the one mechanism that joins them.
//!
//! Each method has its own file in this folder, named after [`Method::name`]; the code
//! they share lives in `shared/` (`targets.wgsl`, the frame's fragment outputs;
//! `light.wgsl`, the sun's and the sky's colours; `fullscreen.wgsl`, the triangle over
//! the viewport; `common.wgsl`, `base_polygon.wgsl`, `depth_ray.wgsl`, `march.wgsl`,
//! `aux_faces.wgsl`, `facade.wgsl`, `pyramid.wgsl`, `pyramid_walk.wgsl` (the steps
//! of the maximum-pyramid walks), `tile_bounds.wgsl`,
//! `volume_proxy.wgsl`, `shadow.wgsl`; the lit frames' sky is `sky.wgsl`). Other
//! crates' shaders (the viewer's) import these through [`resolve_with`], with a lookup
//! that falls back on [`source`]. A file pulls another in with a line
//! of the form `// #import shared/other.wgsl` (paths from this folder): the resolver inlines
//! each imported file once, before the importing file's own text, so every entry
//! point is a plain, self-contained WGSL module that naga, browsers and other
//! engines can read. The comment form keeps each file valid WGSL on its own.

use protrude::Method;

/// Every WGSL file, by name.
const SOURCES: &[(&str, &str)] = &[
    ("shared/targets.wgsl", include_str!("shared/targets.wgsl")),
    ("shared/light.wgsl", include_str!("shared/light.wgsl")),
    ("shared/fullscreen.wgsl", include_str!("shared/fullscreen.wgsl")),
    ("shared/common.wgsl", include_str!("shared/common.wgsl")),
    ("shared/base_polygon.wgsl", include_str!("shared/base_polygon.wgsl")),
    ("shared/depth_ray.wgsl", include_str!("shared/depth_ray.wgsl")),
    ("shared/march.wgsl", include_str!("shared/march.wgsl")),
    ("shared/aux_faces.wgsl", include_str!("shared/aux_faces.wgsl")),
    ("shared/facade.wgsl", include_str!("shared/facade.wgsl")),
    ("shared/pyramid.wgsl", include_str!("shared/pyramid.wgsl")),
    ("shared/pyramid_walk.wgsl", include_str!("shared/pyramid_walk.wgsl")),
    ("shared/tile_bounds.wgsl", include_str!("shared/tile_bounds.wgsl")),
    ("shared/volume_proxy.wgsl", include_str!("shared/volume_proxy.wgsl")),
    ("shared/shadow.wgsl", include_str!("shared/shadow.wgsl")),
    ("shared/exact_walk.wgsl", include_str!("shared/exact_walk.wgsl")),
    ("shared/beam.wgsl", include_str!("shared/beam.wgsl")),
    ("sky.wgsl", include_str!("sky.wgsl")),
    ("texture.wgsl", include_str!("texture.wgsl")),
    ("parallax_offset.wgsl", include_str!("parallax_offset.wgsl")),
    ("steep_parallax.wgsl", include_str!("steep_parallax.wgsl")),
    ("pom.wgsl", include_str!("pom.wgsl")),
    ("relief.wgsl", include_str!("relief.wgsl")),
    ("distance.wgsl", include_str!("distance.wgsl")),
    ("protruded.wgsl", include_str!("protruded.wgsl")),
    ("protruded_exact.wgsl", include_str!("protruded_exact.wgsl")),
    ("mesh.wgsl", include_str!("mesh.wgsl")),
    ("hybrid.wgsl", include_str!("hybrid.wgsl")),
    ("models.wgsl", include_str!("models.wgsl")),
];

#[cfg(test)]
pub(crate) mod validation;

/// The directive that imports another file.
const IMPORT: &str = "// #import ";

/// A shader file that could not be assembled.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ShaderSourceError {
    /// A file (or an import) names a file that does not exist.
    #[error("shader {from} imports unknown file {name}")]
    UnknownFile {
        /// The importing file (or "request" for a top-level request).
        from: String,
        /// The missing name.
        name: String,
    },
    /// Files import each other in a cycle.
    #[error("shader import cycle: {0}")]
    Cycle(String),
}

/// What a method rasterises to get its fragments.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Geometry {
    /// The base polygon, one quad per ground tile (a triangle strip of 4 vertices per
    /// instance): the paper's methods and the depth-based ones.
    BasePolygon,
    /// The back faces of the whole volume's bounding box (a triangle list of 36
    /// vertices, one instance, front faces culled): `protruded-exact`, whose one
    /// fragment per pixel walks every ground tile its ray crosses.
    VolumeBox,
    /// The column surface as triangles, one indexed vertex buffer per ground tile
    /// (`crate::mesh`), back faces culled: `mesh`.
    Mesh,
}

/// How a method is built from the WGSL files: which file, which entry points, and
/// which pipeline constants specialise it.
#[derive(Clone, Debug)]
pub struct MethodShader {
    /// The WGSL file, named after the method (several methods may share one).
    pub file: &'static str,
    /// What its main draw rasterises.
    pub geometry: Geometry,
    /// The main draw's vertex stage.
    pub vertex: &'static str,
    /// The main draw's fragment stage.
    pub fragment: &'static str,
    /// The auxiliary faces' vertex and fragment stages, for methods that draw them.
    pub aux: Option<(&'static str, &'static str)>,
    /// Pipeline-overridable constants (WGSL `override`) and their values.
    pub constants: &'static [(&'static str, f64)],
}

/// The shader of a method.
pub fn method_shader(method: Method) -> MethodShader {
    let plain = |file| MethodShader {
        file,
        geometry: Geometry::BasePolygon,
        vertex: "vs_base",
        fragment: "fs_main",
        aux: None,
        constants: &[],
    };
    match method {
        Method::Texture => plain("texture.wgsl"),
        Method::ParallaxOffset => plain("parallax_offset.wgsl"),
        Method::SteepParallax => plain("steep_parallax.wgsl"),
        Method::Pom => plain("pom.wgsl"),
        Method::Relief => plain("relief.wgsl"),
        Method::Distance => plain("distance.wgsl"),
        Method::Protruded => plain("protruded.wgsl"),
        Method::ProtrudedExtended => {
            MethodShader { constants: &[("RESAMPLE_OVER_DRAWN", 1.0)], ..plain("protruded.wgsl") }
        }
        Method::ProtrudedAux => MethodShader { aux: Some(("vs_aux", "fs_aux")), ..plain("protruded.wgsl") },
        Method::ProtrudedSteep => {
            MethodShader { aux: Some(("vs_aux", "fs_aux")), constants: &[("STEEP", 1.0)], ..plain("protruded.wgsl") }
        }
        Method::ProtrudedExact => {
            MethodShader { geometry: Geometry::VolumeBox, vertex: "vs_volume", ..plain("protruded_exact.wgsl") }
        }
        Method::Mesh => {
            MethodShader { geometry: Geometry::Mesh, vertex: "vs_mesh", fragment: "fs_mesh", ..plain("mesh.wgsl") }
        }
        // The walk half; the mesh half is `mesh`'s pipeline (src/hybrid.rs draws both).
        Method::Hybrid => MethodShader {
            geometry: Geometry::VolumeBox,
            vertex: "vs_volume",
            fragment: "fs_hybrid",
            constants: &[("HYBRID", 1.0)],
            ..plain("hybrid.wgsl")
        },
        _ => unreachable!("every method has a shader"),
    }
}

/// The names of every WGSL file.
pub fn file_names() -> impl Iterator<Item = &'static str> {
    SOURCES.iter().map(|(n, _)| *n)
}

/// The raw text of one file.
pub fn source(name: &str) -> Option<&'static str> {
    SOURCES.iter().find(|(n, _)| *n == name).map(|(_, s)| *s)
}

/// Assembles a file with all its imports inlined, each once, dependencies first.
pub fn resolve(name: &str) -> Result<String, ShaderSourceError> {
    resolve_with(name, &source)
}

/// [`resolve`] for a file of another crate: `own` are that crate's files (name and
/// text), looked up first; they may import this crate's files (`shared/...`).
pub fn resolve_over(name: &str, own: &[(&str, &'static str)]) -> Result<String, ShaderSourceError> {
    resolve_with(name, &|n| own.iter().find(|(f, _)| *f == n).map(|(_, text)| *text).or_else(|| source(n)))
}

/// [`resolve`] over any set of files; the lookup returns a file's text by name.
pub fn resolve_with<'a>(name: &str, lookup: &dyn Fn(&str) -> Option<&'a str>) -> Result<String, ShaderSourceError> {
    let mut out = String::new();
    let mut done = Vec::new();
    let mut stack = Vec::new();
    append(name, "request", lookup, &mut out, &mut done, &mut stack)?;
    Ok(out)
}

fn append<'a>(
    name: &str,
    from: &str,
    lookup: &dyn Fn(&str) -> Option<&'a str>,
    out: &mut String,
    done: &mut Vec<String>,
    stack: &mut Vec<String>,
) -> Result<(), ShaderSourceError> {
    if done.iter().any(|d| d == name) {
        return Ok(());
    }
    if stack.iter().any(|s| s == name) {
        stack.push(name.to_owned());
        return Err(ShaderSourceError::Cycle(stack.join(" -> ")));
    }
    let text =
        lookup(name).ok_or_else(|| ShaderSourceError::UnknownFile { from: from.to_owned(), name: name.to_owned() })?;
    stack.push(name.to_owned());
    for line in text.lines() {
        if let Some(dep) = line.trim().strip_prefix(IMPORT) {
            append(dep.trim(), name, lookup, out, done, stack)?;
        }
    }
    stack.pop();
    out.push_str(&format!("// ---- {name} ----\n"));
    out.push_str(text);
    out.push('\n');
    done.push(name.to_owned());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn files(name: &str) -> Option<&'static str> {
        match name {
            "a" => Some("// #import b\n// #import c\nA"),
            "b" => Some("// #import c\nB"),
            "c" => Some("C"),
            "loop1" => Some("// #import loop2\n"),
            "loop2" => Some("// #import loop1\n"),
            "broken" => Some("// #import nowhere\n"),
            _ => None,
        }
    }

    #[test]
    fn imports_are_inlined_once_dependencies_first() {
        let text = resolve_with("a", &files).unwrap();
        let body: Vec<&str> = text.lines().filter(|l| !l.starts_with("//")).collect();
        assert_eq!(body, ["C", "B", "A"]);
    }

    #[test]
    fn cycles_and_missing_files_are_errors() {
        assert!(matches!(resolve_with("loop1", &files), Err(ShaderSourceError::Cycle(_))));
        let err = resolve_with("broken", &files).unwrap_err().to_string();
        assert!(err.contains("broken") && err.contains("nowhere"), "{err}");
    }

    #[test]
    fn every_method_has_a_shader_file() {
        for &m in Method::ALL {
            let shader = method_shader(m);
            assert!(source(shader.file).is_some(), "no shader file for {m}");
            // Named after the method, or after the method it specialises.
            let stem = shader.file.trim_end_matches(".wgsl");
            assert!(m.name().replace('-', "_").starts_with(stem), "{m} lives in {}", shader.file);
        }
    }
}
