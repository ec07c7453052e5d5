//! How the renderer filters its texture lookups (issue 11): the colour texture and the
//! facade atlas read at the surface point a method found.
//!
//! [`TextureFilter::Mip`] reads mip-mapped textures at the level of the pixel's
//! footprint on the found face, from ray differentials (Igehy 1999): the rays of the
//! neighbouring pixels intersected with the face's plane. So distant roofs and facades
//! show the mean of the texels a pixel covers instead of one of them, chosen by the
//! pixel's position (aliasing). [`TextureFilter::Nearest`] keeps the unfiltered lookup
//! (bilinear at level 0), to compare with.

use crate::error::{Error, Result};

/// The texture lookup of the found point's colour.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TextureFilter {
    /// Level 0 only, bilinear: one sample of the full-resolution texture, however many
    /// texels the pixel covers (what every method did before filtering).
    Nearest,
    /// Mip-mapped: the level that matches the pixel's footprint on the found face,
    /// sampled several times along the footprint where it is long and thin
    /// (anisotropic), trilinear.
    Mip,
}

impl TextureFilter {
    /// Every filter, in the order the help lists them.
    pub const ALL: &'static [TextureFilter] = &[TextureFilter::Nearest, TextureFilter::Mip];

    /// Its name on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            TextureFilter::Nearest => "nearest",
            TextureFilter::Mip => "mip",
        }
    }

    /// The filter called `name` (`nearest` or `mip`).
    pub fn parse(name: &str) -> Result<Self> {
        Self::ALL.iter().copied().find(|f| f.name() == name).ok_or_else(|| Error::UnknownName {
            kind: "texture filter",
            name: name.into(),
            expected: "nearest, mip".into(),
        })
    }
}

impl std::fmt::Display for TextureFilter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_bad_names_are_refused() {
        for &f in TextureFilter::ALL {
            assert_eq!(TextureFilter::parse(f.name()).unwrap(), f);
        }
        let message = TextureFilter::parse("linear").unwrap_err().to_string();
        assert!(message.contains("linear") && message.contains("nearest, mip"), "{message}");
    }
}
