//! Both TIFF byte orders: the same GeoTIFF written little-endian (`II`) and big-endian
//! (`MM`) imports to the same terrain. The `tiff` crate's encoder writes the machine's
//! order only, so both files are assembled here by hand: one strip of signed 16-bit
//! samples, uncompressed, with ModelPixelScale, ModelTiepoint and the GeoKeys of a
//! projected CRS (EPSG:25832) in metres, and GDAL's nodata tag.

use protrude_dsm::{build_terrain, no_progress, ImportOptions};

/// Which byte order a file is written in.
#[derive(Clone, Copy)]
enum Order {
    Little,
    Big,
}

/// A little TIFF writer: an IFD of entries, values too large for an entry put after it.
struct Writer {
    order: Order,
}

impl Writer {
    fn u16(&self, v: u16) -> [u8; 2] {
        match self.order {
            Order::Little => v.to_le_bytes(),
            Order::Big => v.to_be_bytes(),
        }
    }

    fn u32(&self, v: u32) -> [u8; 4] {
        match self.order {
            Order::Little => v.to_le_bytes(),
            Order::Big => v.to_be_bytes(),
        }
    }

    fn f64(&self, v: f64) -> [u8; 8] {
        match self.order {
            Order::Little => v.to_le_bytes(),
            Order::Big => v.to_be_bytes(),
        }
    }

    /// The file: `width` x `height` samples, row-major.
    fn file(&self, width: u16, height: u16, samples: &[i16]) -> Vec<u8> {
        const SHORT: u16 = 3;
        const LONG: u16 = 4;
        const DOUBLE: u16 = 12;
        const ASCII: u16 = 2;
        let geokeys: [u16; 16] = [1, 1, 0, 3, 1024, 0, 1, 1, 1025, 0, 1, 1, 3072, 0, 1, 25832];
        let scale = [0.5, 0.5, 0.0];
        let tiepoint = [0.0, 0.0, 0.0, 386_000.0, 6_672_000.0, 0.0];
        let nodata = b"-9999\0";
        let entries = 14u32;
        let ifd_end = 8 + 2 + 12 * entries + 4;
        // The values that do not fit in an entry, in this order after the IFD.
        let scale_at = ifd_end;
        let tie_at = scale_at + 24;
        let keys_at = tie_at + 48;
        let nodata_at = keys_at + 32;
        let data_at = nodata_at + nodata.len() as u32;
        let data_len = samples.len() as u32 * 2;

        let mut out = Vec::new();
        out.extend_from_slice(match self.order {
            Order::Little => b"II",
            Order::Big => b"MM",
        });
        out.extend_from_slice(&self.u16(42));
        out.extend_from_slice(&self.u32(8));
        out.extend_from_slice(&self.u16(entries as u16));
        let mut entry = |tag: u16, kind: u16, count: u32, value: [u8; 4]| {
            out.extend_from_slice(&self.u16(tag));
            out.extend_from_slice(&self.u16(kind));
            out.extend_from_slice(&self.u32(count));
            out.extend_from_slice(&value);
        };
        // A SHORT in an entry sits in the field's first two bytes, in the file's order.
        let short = |v: u16| {
            let b = self.u16(v);
            [b[0], b[1], 0, 0]
        };
        entry(256, SHORT, 1, short(width));
        entry(257, SHORT, 1, short(height));
        entry(258, SHORT, 1, short(16));
        entry(259, SHORT, 1, short(1));
        entry(262, SHORT, 1, short(1));
        entry(273, LONG, 1, self.u32(data_at));
        entry(277, SHORT, 1, short(1));
        entry(278, SHORT, 1, short(height));
        entry(279, LONG, 1, self.u32(data_len));
        entry(339, SHORT, 1, short(2));
        entry(33550, DOUBLE, 3, self.u32(scale_at));
        entry(33922, DOUBLE, 6, self.u32(tie_at));
        entry(34735, SHORT, 16, self.u32(keys_at));
        entry(42113, ASCII, nodata.len() as u32, self.u32(nodata_at));
        out.extend_from_slice(&self.u32(0));
        assert_eq!(out.len() as u32, ifd_end);
        for v in scale.iter().chain(&tiepoint) {
            out.extend_from_slice(&self.f64(*v));
        }
        for k in geokeys {
            out.extend_from_slice(&self.u16(k));
        }
        out.extend_from_slice(nodata);
        for &s in samples {
            out.extend_from_slice(&self.u16(s as u16));
        }
        out
    }
}

#[test]
fn big_and_little_endian_geotiffs_import_the_same() {
    let (w, h) = (12u16, 8u16);
    // Ground at 100..=111 m rising eastwards, a 40 m tower, one nodata texel.
    let mut samples: Vec<i16> = (0..h)
        .flat_map(|j| {
            (0..w).map(move |i| if (3..6).contains(&i) && (2..5).contains(&j) { 140 } else { 100 + i as i16 })
        })
        .collect();
    samples[7 * w as usize + 10] = -9999;
    let dir = protrude_test_support::scratch("byte-order");
    let mut terrains = Vec::new();
    for (name, order) in [("little.tif", Order::Little), ("big.tif", Order::Big)] {
        let path = dir.join(name);
        std::fs::write(&path, Writer { order }.file(w, h, &samples)).unwrap();
        let t =
            build_terrain(&path, &ImportOptions::default(), &mut no_progress).unwrap_or_else(|e| panic!("{name}: {e}"));
        terrains.push(t);
    }
    let (le, be) = (&terrains[0], &terrains[1]);
    assert_eq!((be.heightfield.width(), be.heightfield.height()), (12, 8));
    assert_eq!(be.heightfield, le.heightfield, "the same heights in both byte orders");
    assert_eq!((be.base, be.height_scale), (le.base, le.height_scale));
    // The georeference was read, in metres: 12 x 8 texels of 0.5 m.
    assert_eq!(be.base.size().to_array(), [6.0, 4.0]);
    assert_eq!((be.report.nodata_samples, be.report.filled), (1, 1), "the nodata texel, read from the tag, is filled");
    assert!(be.report.georeference.contains("25832"), "{}", be.report.georeference);
    // The tower stands 40 m above the ground next to it.
    assert!(be.height_scale > 30.0, "{}", be.height_scale);
}
