//! The rendering methods and the settings of their ray search.

use crate::error::{Error, Result};

/// A per-pixel displacement method. Each has its own WGSL file in `protrude-gpu`'s
/// `shaders/` folder, named after [`Method::name`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Method {
    /// Plain texture mapping: the pixel shows the polygon point it covers (Fig. 6a).
    Texture,
    /// Relief mapping as Policarpo, Oliveira & Comba (I3D 2005) publish it: the
    /// polygon is the *top* of the volume and the heightmap is read as depth
    /// (`1 - height`), linear search then binary search. Fed protrusions, the ground
    /// sinks below the polygon by the height scale (the paper's Fig. 3).
    Relief,
    /// Protruded displacement mapping, Yoo & Han 2006 §3.1: the polygon is height 0,
    /// the search runs from where the view ray crosses the top plane down to the
    /// polygon, linear steps then binary steps.
    Protruded,
}

impl Method {
    /// Every method, in the order they are reported.
    pub const ALL: &'static [Method] = &[Method::Texture, Method::Relief, Method::Protruded];

    /// The method's name on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            Method::Texture => "texture",
            Method::Relief => "relief",
            Method::Protruded => "protruded",
        }
    }

    /// Looks a method up by name.
    pub fn from_name(name: &str) -> Result<Self> {
        Self::ALL.iter().copied().find(|m| m.name() == name).ok_or_else(|| Error::UnknownName {
            kind: "method",
            name: name.into(),
            expected: Self::ALL.iter().map(|m| m.name()).collect::<Vec<_>>().join(", "),
        })
    }

    /// Parses a comma-separated list of names, or `all`.
    pub fn parse_list(list: &str) -> Result<Vec<Self>> {
        if list.trim() == "all" {
            return Ok(Self::ALL.to_vec());
        }
        list.split(',').map(|n| Self::from_name(n.trim())).collect()
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The step counts of the linear-then-binary ray search (paper §3.1, Fig. 5).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MarchSettings {
    /// Linear steps from where the ray enters the volume to where it meets the polygon.
    pub linear_steps: u32,
    /// Bisections of the last linear interval.
    pub binary_steps: u32,
}

impl MarchSettings {
    /// The most linear steps accepted.
    pub const MAX_LINEAR: u32 = 4096;
    /// The most binary steps accepted (beyond ~24 an f32 interval stops shrinking).
    pub const MAX_BINARY: u32 = 32;

    /// Settings with both counts checked: `1..=MAX_LINEAR` linear, `0..=MAX_BINARY` binary.
    pub fn new(linear_steps: u32, binary_steps: u32) -> Result<Self> {
        if !(1..=Self::MAX_LINEAR).contains(&linear_steps) {
            return Err(Error::invalid("linear steps", linear_steps, format!("must be 1..={}", Self::MAX_LINEAR)));
        }
        if binary_steps > Self::MAX_BINARY {
            return Err(Error::invalid("binary steps", binary_steps, format!("must be 0..={}", Self::MAX_BINARY)));
        }
        Ok(MarchSettings { linear_steps, binary_steps })
    }
}

impl Default for MarchSettings {
    /// 32 linear and 8 binary steps: enough that the box scene's 96-texel-wide box is
    /// never stepped over, even at grazing angles, at 640x480.
    fn default() -> Self {
        MarchSettings { linear_steps: 32, binary_steps: 8 }
    }
}
