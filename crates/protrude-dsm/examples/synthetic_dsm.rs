//! Writes a synthetic city DSM as GeoTIFF, to measure and try `import-dsm` and `tiles
//! build` on large rasters and mosaics:
//! `cargo run --release -p protrude-dsm --example synthetic_dsm -- OUT.tif [SIDE [PIECES]]`.
//!
//! Float32 elevations in EPSG:25832 at 0.5 m per texel, Deflate-compressed strips of 16
//! rows: rolling ground about 40 m, a grid of blocks of flat-roofed buildings 6 to 60 m
//! tall, and a nodata hole (GDAL_NODATA -9999) of 1 % of the area. With PIECES = N > 1
//! the same raster is written as an N x N mosaic of files `OUT-ROW-COL.tif`, each with
//! its own georeference, as national surface models are delivered.

use std::io::BufWriter;
use tiff::encoder::{colortype::Gray32Float, Compression, TiffEncoder};
use tiff::tags::Tag;

fn hash(i: u32, j: u32) -> u32 {
    let mut h = i.wrapping_mul(0x9E37_79B9) ^ j.wrapping_mul(0x85EB_CA6B);
    h ^= h >> 15;
    h = h.wrapping_mul(0x2C1B_3C6D);
    h ^ (h >> 12)
}

/// The elevation of texel `(i, j)` of the whole `side x side` raster.
fn elevation(i: u32, j: u32, side: u32) -> f32 {
    let block = 96; // texels: 48 m blocks with 12 m streets
    let (x, y) = (i as f32 / side as f32, j as f32 / side as f32);
    let ground = 40.0 + 6.0 * (x * 7.0).sin() * (y * 5.0).cos() + 0.02 * (hash(i, j) % 8) as f32;
    let (bi, bj) = (i / block, j / block);
    let (li, lj) = (i % block, j % block);
    let lot = hash(bi * 4 + li / 42, bj * 4 + lj / 42);
    let built = li >= 12 && lj >= 12 && li % 42 < 38 && lj % 42 < 38 && !lot.is_multiple_of(5);
    let hole = (x - 0.7).powi(2) + (y - 0.3).powi(2) < 0.0032;
    if hole {
        -9999.0
    } else if built {
        ground.floor() + 6.0 + (lot % 19) as f32 * 3.0
    } else {
        ground
    }
}

/// Writes texels `[x0, x0 + w) x [y0, y0 + h)` of the raster as one GeoTIFF.
fn write(out: &str, side: u32, (x0, y0, w, h): (u32, u32, u32, u32)) -> Result<(), Box<dyn std::error::Error>> {
    let mut file = BufWriter::new(std::fs::File::create(out)?);
    let mut tiff = TiffEncoder::new(&mut file)?.with_compression(Compression::Deflate(Default::default()));
    let mut image = tiff.new_image::<Gray32Float>(w, h)?;
    image.rows_per_strip(16)?;
    let dir = image.encoder();
    dir.write_tag(Tag::ModelPixelScaleTag, &[0.5f64, 0.5, 0.0][..])?;
    let (east, north) = (385_000.0 + 0.5 * x0 as f64, 6_672_000.0 - 0.5 * y0 as f64);
    dir.write_tag(Tag::ModelTiepointTag, &[0.0f64, 0.0, 0.0, east, north, 0.0][..])?;
    dir.write_tag(Tag::GeoKeyDirectoryTag, &[1u16, 1, 0, 3, 1024, 0, 1, 1, 3072, 0, 1, 25832, 4099, 0, 1, 9001][..])?;
    dir.write_tag(Tag::Unknown(42113), "-9999")?;
    // The encoder compresses only what `write_data` is given, so each file is built whole.
    let data: Vec<f32> = (y0..y0 + h).flat_map(|j| (x0..x0 + w).map(move |i| elevation(i, j, side))).collect();
    image.write_data(&data)?;
    println!("wrote {out}: {w}x{h} float32 texels at 0.5 m");
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let out = args.next().ok_or("usage: synthetic_dsm OUT.tif [SIDE [PIECES]]")?;
    let side: u32 = args.next().map(|s| s.parse()).transpose()?.unwrap_or(4096);
    let pieces: u32 = args.next().map(|s| s.parse()).transpose()?.unwrap_or(1).clamp(1, side);
    if pieces == 1 {
        return write(&out, side, (0, 0, side, side));
    }
    let stem = out.strip_suffix(".tif").unwrap_or(&out);
    let edges: Vec<u32> = (0..=pieces).map(|k| side * k / pieces).collect();
    for row in 0..pieces as usize {
        for col in 0..pieces as usize {
            let rect = (edges[col], edges[row], edges[col + 1] - edges[col], edges[row + 1] - edges[row]);
            write(&format!("{stem}-{row}-{col}.tif"), side, rect)?;
        }
    }
    Ok(())
}
