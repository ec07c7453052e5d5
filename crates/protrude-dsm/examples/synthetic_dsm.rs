//! Writes a synthetic city DSM as a GeoTIFF, to measure and try `import-dsm` on large
//! rasters: `cargo run --release -p protrude-dsm --example synthetic_dsm -- OUT.tif [SIDE]`.
//!
//! Float32 elevations in EPSG:25832 at 0.5 m per texel, Deflate-compressed strips of 16
//! rows: rolling ground about 40 m, a grid of blocks of flat-roofed buildings 6 to 60 m
//! tall, and a nodata hole (GDAL_NODATA -9999) of 1 % of the area.

use std::io::BufWriter;
use tiff::encoder::{colortype::Gray32Float, Compression, TiffEncoder};
use tiff::tags::Tag;

fn hash(i: u32, j: u32) -> u32 {
    let mut h = i.wrapping_mul(0x9E37_79B9) ^ j.wrapping_mul(0x85EB_CA6B);
    h ^= h >> 15;
    h = h.wrapping_mul(0x2C1B_3C6D);
    h ^ (h >> 12)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let out = args.next().ok_or("usage: synthetic_dsm OUT.tif [SIDE]")?;
    let side: u32 = args.next().map(|s| s.parse()).transpose()?.unwrap_or(4096);
    let (w, h) = (side, side);
    let mut file = BufWriter::new(std::fs::File::create(&out)?);
    let mut tiff = TiffEncoder::new(&mut file)?.with_compression(Compression::Deflate(Default::default()));
    let mut image = tiff.new_image::<Gray32Float>(w, h)?;
    image.rows_per_strip(16)?;
    let dir = image.encoder();
    dir.write_tag(Tag::ModelPixelScaleTag, &[0.5f64, 0.5, 0.0][..])?;
    dir.write_tag(Tag::ModelTiepointTag, &[0.0f64, 0.0, 0.0, 385_000.0, 6_672_000.0, 0.0][..])?;
    dir.write_tag(Tag::GeoKeyDirectoryTag, &[1u16, 1, 0, 3, 1024, 0, 1, 1, 3072, 0, 1, 25832, 4099, 0, 1, 9001][..])?;
    dir.write_tag(Tag::Unknown(42113), "-9999")?;
    let block = 96; // texels: 48 m blocks with 12 m streets
                    // The encoder compresses only what `write_data` is given, so the image is built whole.
    let mut data = Vec::with_capacity(w as usize * h as usize);
    {
        for j in 0..h {
            for i in 0..w {
                let (x, y) = (i as f32 / w as f32, j as f32 / h as f32);
                let ground = 40.0 + 6.0 * (x * 7.0).sin() * (y * 5.0).cos() + 0.02 * (hash(i, j) % 8) as f32;
                let (bi, bj) = (i / block, j / block);
                let (li, lj) = (i % block, j % block);
                let lot = hash(bi * 4 + li / 42, bj * 4 + lj / 42);
                let built = li >= 12 && lj >= 12 && li % 42 < 38 && lj % 42 < 38 && !lot.is_multiple_of(5);
                let hole = (x - 0.7).powi(2) + (y - 0.3).powi(2) < 0.0032;
                data.push(if hole {
                    -9999.0
                } else if built {
                    ground.floor() + 6.0 + (lot % 19) as f32 * 3.0
                } else {
                    ground
                });
            }
        }
    }
    image.write_data(&data)?;
    println!("wrote {out}: {w}x{h} float32 texels at 0.5 m");
    Ok(())
}
