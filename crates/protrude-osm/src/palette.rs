//! The colors of the imported city's texture: ground, areas, streets and roofs.

/// Bare ground.
pub const GROUND: [u8; 3] = [198, 193, 182];
/// Parks, grass, meadows, scrub.
pub const GREEN: [u8; 3] = [134, 170, 100];
/// Woods and forests.
pub const FOREST: [u8; 3] = [100, 140, 80];
/// Lakes, ponds, rivers.
pub const WATER: [u8; 3] = [104, 150, 198];
/// Paved pedestrian squares.
pub const PAVEMENT: [u8; 3] = [184, 178, 168];
/// The roof colors a building's hash picks from.
pub const ROOFS: [[u8; 3]; 8] = [
    [170, 94, 76],
    [122, 122, 126],
    [88, 88, 94],
    [152, 138, 120],
    [112, 130, 122],
    [178, 172, 162],
    [134, 98, 86],
    [98, 106, 118],
];

/// Motorways, trunk, primary and secondary roads.
pub const STREET_MAJOR: [u8; 3] = [92, 92, 98];
/// Tertiary, residential and living streets.
pub const STREET_MINOR: [u8; 3] = [116, 116, 120];
/// Service roads and unknown classes.
pub const STREET_SERVICE: [u8; 3] = [138, 138, 140];
/// Footways, paths, cycleways and pedestrian streets.
pub const STREET_PATH: [u8; 3] = [214, 205, 186];
/// Tracks.
pub const STREET_TRACK: [u8; 3] = [170, 152, 124];

/// A roof color from [`ROOFS`] by a building's hash `h`, each channel moved by up to
/// ±8 by it.
pub fn roof_color(h: u64) -> [u8; 3] {
    let base = ROOFS[(h % ROOFS.len() as u64) as usize];
    let mut out = [0u8; 3];
    for (c, (o, b)) in out.iter_mut().zip(base).enumerate() {
        let jitter = ((h >> (24 + 8 * c)) & 15) as i32 - 8;
        *o = (b as i32 + jitter).clamp(0, 255) as u8;
    }
    out
}
