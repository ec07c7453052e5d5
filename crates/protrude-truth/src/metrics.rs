//! Comparing a rendered frame with the ground truth.
//!
//! Three numbers, each answering one question (see [`Metrics`]):
//! does the frame show the right *thing* in each pixel (coverage), does it *look* the
//! same (FLIP), and is what it shows at the right *depth* (hit distance); a fourth,
//! wall accuracy, for the methods that tell walls from tops; and of lit frames a
//! fifth: is each visible point in sun or shadow as in the truth.
//!
//! A metric taken over some of the pixels only (the hit distance, the walls) is a
//! [`Measured`]: its value *and* the number of pixels it is over, with no value at
//! all over no pixels, so a view where a method draws nothing to measure does not
//! read as a perfect score.

use protrude::{Frame, ImageSize};

/// A metric over a set of pixels that may be empty.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measured {
    /// The mean or fraction; `None` over no pixels (nothing to measure, which is
    /// neither a perfect nor a failing score).
    pub value: Option<f64>,
    /// How many pixels it is over.
    pub pixels: usize,
}

impl Measured {
    /// The mean of values summing to `sum` over `pixels` pixels.
    pub fn mean(sum: f64, pixels: usize) -> Self {
        Measured { value: (pixels > 0).then(|| sum / pixels as f64), pixels }
    }

    /// The fraction `count / pixels`.
    pub fn fraction(count: usize, pixels: usize) -> Self {
        Self::mean(count as f64, pixels)
    }

    /// The value with `digits` decimals, or "-" over no pixels.
    pub fn format(&self, digits: usize) -> String {
        self.value.map(|v| format!("{v:.digits$}")).unwrap_or_else(|| "-".into())
    }
}

/// How far a test frame is from a reference frame. All are 0 for identical frames
/// (wall accuracy 1), the partial ones where they have pixels to be over.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Metrics {
    /// Fraction of all pixels whose [`PixelClass::coverage`](protrude::PixelClass::coverage)
    /// differs between reference and test: background, ground and protrusion, walls
    /// counting as protrusion (a method need not tell walls from tops to cover them).
    pub coverage_mismatch: f64,
    /// Mean of the LDR-FLIP error map of the RGB colour images (alpha dropped), at
    /// [`nv_flip::DEFAULT_PIXELS_PER_DEGREE`]; 0 (identical) to 1.
    pub flip_mean: f64,
    /// Mean relative distance error, `|d_test - d_ref| / d_ref` with `d` the distance
    /// from the eye, over the pixels that are not background in *both* frames (no
    /// value if there are none). It measures whether a method puts what it shows at the right
    /// depth: a method can paint the right colour at the wrong place (relief mapping's
    /// sunken ground) and only this number sees it. A reference distance of 0 (the
    /// eye inside a column) counts the absolute difference instead; a non-finite test
    /// distance on a non-background pixel makes the mean infinite.
    pub hit_error: Measured,
    /// [`Self::hit_error`]'s value, 0 over no pixels: a plain number for thresholds
    /// in tests. Reports print `hit_error`, which says when there is nothing to measure.
    pub hit_error_mean: f64,
    /// Wall detection accuracy: over the pixels that show a protrusion (top or wall)
    /// in both frames, the fraction whose wall / top label agrees with the reference.
    /// No value when no pixel is in question. Only meaningful for methods that detect walls
    /// (see `Method::detects_walls`); for the others it is the fraction of protrusion
    /// pixels that are tops.
    pub walls: Measured,
    /// [`Self::walls`]'s value, 1 over no pixels: a plain number for thresholds in
    /// tests. Reports print `walls`, which says when there is nothing to measure.
    pub wall_accuracy: f64,
    /// Number of pixels compared: those coverage and FLIP are over.
    pub pixels: usize,
    /// Of two lit frames (both with a `shadow` buffer, see [`protrude::light`]): the
    /// fraction of the [`Metrics::shadow_pixels`] whose lit/shadow state differs
    /// from the reference's. `None` when either frame is unlit.
    pub shadow_mismatch: Option<f64>,
    /// The pixels `shadow_mismatch` is over: those visible (not background) in both
    /// frames; 0 when either frame is unlit.
    pub shadow_pixels: usize,
}

/// Why two frames cannot be compared.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MetricsError {
    /// The frames have different sizes.
    #[error(
        "cannot compare frames of different sizes: the reference is {}x{} but the test frame is {}x{}",
        reference.width, reference.height, test.width, test.height
    )]
    SizeMismatch {
        /// The reference frame's size.
        reference: ImageSize,
        /// The test frame's size.
        test: ImageSize,
    },
    /// A frame's buffers do not match its size.
    #[error("the {which} frame is {}x{} ({} pixels) but its {buffer} buffer holds {len} entries",
        size.width, size.height, size.pixels())]
    MalformedFrame {
        /// "reference" or "test".
        which: &'static str,
        /// The size the frame claims.
        size: ImageSize,
        /// The buffer that does not match: "color", "class" or "hit".
        buffer: &'static str,
        /// How many entries it holds.
        len: usize,
    },
}

/// Checks that both frames are well formed and of the same size.
fn check(reference: &Frame, test: &Frame) -> Result<(), MetricsError> {
    for (which, f) in [("reference", reference), ("test", test)] {
        let n = f.size.pixels();
        for (buffer, len) in [("color", f.color.len()), ("class", f.class.len()), ("hit", f.hit.len())] {
            if len != n {
                return Err(MetricsError::MalformedFrame { which, size: f.size, buffer, len });
            }
        }
    }
    if reference.size != test.size {
        return Err(MetricsError::SizeMismatch { reference: reference.size, test: test.size });
    }
    Ok(())
}

/// The LDR-FLIP error map of the two colour images.
fn flip_map(reference: &Frame, test: &Frame) -> nv_flip::FlipImageFloat {
    let rgb = |f: &Frame| {
        let data: Vec<u8> = f.color.iter().flat_map(|c| [c[0], c[1], c[2]]).collect();
        nv_flip::FlipImageRgb8::with_data(f.size.width, f.size.height, &data)
    };
    nv_flip::flip(rgb(reference), rgb(test), nv_flip::DEFAULT_PIXELS_PER_DEGREE)
}

/// Compares a test frame with a reference frame (normally [`crate::trace`]'s).
///
/// Fails if the sizes differ or a frame's buffers do not match its size.
pub fn compare(reference: &Frame, test: &Frame) -> Result<Metrics, MetricsError> {
    check(reference, test)?;
    let pixels = reference.size.pixels();
    let n = pixels as f64;

    let flip_sum: f64 = flip_map(reference, test).to_vec().iter().map(|&e| e as f64).sum();

    let (mut depth_sum, mut depth_count) = (0.0f64, 0usize);
    for i in 0..pixels {
        let background = protrude::PixelClass::Background;
        if reference.class[i] == background || test.class[i] == background {
            continue;
        }
        let (d_ref, d_test) = (reference.hit[i][3] as f64, test.hit[i][3] as f64);
        let diff = (d_test - d_ref).abs();
        depth_sum += if d_ref > 0.0 { diff / d_ref } else { diff };
        depth_count += 1;
    }

    let (mut wall_agree, mut wall_total) = (0usize, 0usize);
    for (r, t) in reference.class.iter().zip(&test.class) {
        let protrusion = protrude::PixelClass::Protrusion;
        if r.coverage() == protrusion && t.coverage() == protrusion {
            wall_total += 1;
            wall_agree += usize::from((*r == protrude::PixelClass::Wall) == (*t == protrude::PixelClass::Wall));
        }
    }

    let lit = |f: &Frame| f.shadow.len() == pixels;
    let (mut shadow_differs, mut shadow_pixels) = (0usize, 0usize);
    if lit(reference) && lit(test) {
        for i in 0..pixels {
            let background = protrude::PixelClass::Background;
            if reference.class[i] != background && test.class[i] != background {
                shadow_pixels += 1;
                shadow_differs += usize::from(reference.shadow[i] != test.shadow[i]);
            }
        }
    }
    let shadow_mismatch = (lit(reference) && lit(test)).then(|| {
        if shadow_pixels == 0 {
            0.0
        } else {
            shadow_differs as f64 / shadow_pixels as f64
        }
    });

    Ok(Metrics {
        shadow_mismatch,
        shadow_pixels,
        coverage_mismatch: coverage_fraction(reference, test),
        walls: Measured::fraction(wall_agree, wall_total),
        wall_accuracy: Measured::fraction(wall_agree, wall_total).value.unwrap_or(1.0),
        flip_mean: flip_sum / n,
        hit_error: Measured::mean(depth_sum, depth_count),
        hit_error_mean: Measured::mean(depth_sum, depth_count).value.unwrap_or(0.0),
        pixels,
    })
}

/// The fraction of pixels whose coverage (background, ground or protrusion: walls
/// count as protrusion) differs between `reference` and `test`:
/// [`Metrics::coverage_mismatch`] alone, without the colour metrics' cost (what
/// `protrude bench` reports).
pub fn coverage_mismatch(reference: &Frame, test: &Frame) -> Result<f64, MetricsError> {
    check(reference, test)?;
    Ok(coverage_fraction(reference, test))
}

/// [`coverage_mismatch`] of two checked frames.
fn coverage_fraction(reference: &Frame, test: &Frame) -> f64 {
    let mismatched = reference.class.iter().zip(&test.class).filter(|(r, t)| r.coverage() != t.coverage()).count();
    mismatched as f64 / reference.size.pixels() as f64
}

/// The FLIP error map of two frames, coloured with FLIP's magma colour map (black: no
/// error, through purple and orange, to pale yellow: the largest error), RGBA8 with
/// alpha 255, row-major, the frames' size.
pub fn difference_image(reference: &Frame, test: &Frame) -> Result<Vec<[u8; 4]>, MetricsError> {
    check(reference, test)?;
    let coloured = flip_map(reference, test).apply_color_lut(&nv_flip::magma_lut()).to_vec();
    Ok(coloured.chunks_exact(3).map(|c| [c[0], c[1], c[2], 255]).collect())
}

/// The mean FLIP error over the pixels the reference shows as walls: how well a
/// method draws steep faces (paper §4), 0 when the reference shows no wall. Compare
/// against a truth traced with facades to judge facade texturing.
pub fn wall_flip_mean(reference: &Frame, test: &Frame) -> Result<f64, MetricsError> {
    check(reference, test)?;
    let map = flip_map(reference, test).to_vec();
    let (sum, n) = reference
        .class
        .iter()
        .zip(map)
        .filter(|(c, _)| **c == protrude::PixelClass::Wall)
        .fold((0.0f64, 0usize), |(s, n), (_, e)| (s + e as f64, n + 1));
    Ok(if n == 0 { 0.0 } else { sum / n as f64 })
}

/// Silhouette recall at the border (paper §3.2): of the pixels where the reference
/// shows a protrusion whose view ray, continued, meets the base plane *outside* the
/// base quad (pixels no base-polygon method can reach, Fig. 7-8), the fraction the
/// test frame also shows as a protrusion. `None` when the view overflows nowhere.
pub fn overflow_recall(
    scene: &protrude::Scene,
    camera: &protrude::Camera,
    reference: &Frame,
    test: &Frame,
) -> Result<Option<f64>, MetricsError> {
    check(reference, test)?;
    let eye = camera.eye.as_dvec3();
    let (min, max) = (scene.base.min.as_dvec2(), scene.base.max.as_dvec2());
    let (mut hit, mut total) = (0usize, 0usize);
    for i in 0..reference.size.pixels() {
        if reference.class[i].coverage() != protrude::PixelClass::Protrusion {
            continue;
        }
        let p = glam::DVec3::new(reference.hit[i][0] as f64, reference.hit[i][1] as f64, reference.hit[i][2] as f64);
        let d = p - eye;
        if d.z >= 0.0 {
            continue;
        }
        let a = (eye + d * (-eye.z / d.z)).truncate();
        if a.x >= min.x && a.x <= max.x && a.y >= min.y && a.y <= max.y {
            continue;
        }
        total += 1;
        hit += usize::from(test.class[i].coverage() == protrude::PixelClass::Protrusion);
    }
    Ok((total > 0).then(|| hit as f64 / total as f64))
}
