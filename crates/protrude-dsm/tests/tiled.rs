//! A raster wider than the device's largest texture is drawn as a tiled scene, the same
//! picture as on a device that holds it whole.

use protrude::{views, ImageSize, Method, PixelClass, RenderSettings};
use protrude_dsm::{build_terrain, no_progress, ImportOptions};
use protrude_gpu::{AdapterPreference, Backend, GpuContext, Renderer, Tiling};
use protrude_test_support::geotiff::{terrain, Format, TestTiff};
use protrude_test_support::scratch;

#[test]
fn a_raster_larger_than_the_texture_limit_renders_in_tiles_as_it_does_whole() {
    let dir = scratch("tiled");
    let mut tiff = TestTiff::new(Format::F32);
    (tiff.width, tiff.height) = (300, 200);
    tiff.values = terrain(300, 200, true);
    let input = tiff.write(&dir, "wide.tif");
    let scene = build_terrain(&input, &ImportOptions::default(), &mut no_progress).unwrap().to_scene().unwrap();
    let camera = views::default_view(&scene);
    let size = ImageSize { width: 96, height: 72 };
    let required = std::env::var("PROTRUDE_REQUIRE_BACKENDS").unwrap_or_default().contains("vulkan");
    let open = |lower: &dyn Fn(&mut wgpu::Limits)| {
        GpuContext::with_limits(Backend::Vulkan, AdapterPreference::Software, lower)
    };
    let (whole, small) = match (open(&|_| {}), open(&|l| l.max_texture_dimension_2d = 256)) {
        (Ok(a), Ok(b)) => (a, b),
        (Err(e), _) | (_, Err(e)) if !required => return eprintln!("skipped: no Vulkan adapter: {e}"),
        (Err(e), _) | (_, Err(e)) => panic!("Vulkan is required: {e}"),
    };
    let draw = |ctx: GpuContext| {
        let renderer = Renderer::new(ctx).unwrap();
        let gpu_scene = renderer.upload_tiled(&scene, Tiling::WHOLE).unwrap();
        let tiles = gpu_scene.ground_tiles().tile_count();
        let frame = renderer.render(&gpu_scene, &camera, Method::DEFAULT, &RenderSettings::default(), size).unwrap();
        (tiles, frame)
    };
    let (one, reference) = draw(whole);
    let (many, tiled) = draw(small);
    assert_eq!(one, 1);
    assert!(many >= 2, "a 300-texel heightmap on a 256-texel device: {many} tiles");
    let differ = reference.class.iter().zip(&tiled.class).filter(|(a, b)| a != b).count();
    assert!(differ <= 2, "{differ} pixels change class in tiles");
    let shown = tiled.class.iter().filter(|c| **c != PixelClass::Background).count();
    assert!(shown > (96 * 72) / 3, "the terrain fills the view: {shown} pixels");
    let protruding = tiled.class.iter().filter(|c| matches!(c, PixelClass::Protrusion | PixelClass::Wall)).count();
    assert!(protruding > 0, "the buildings stand on the ground");
}
