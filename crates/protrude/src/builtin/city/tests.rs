use super::building::{Part, Roof, ROOF_FLAT, ROOF_KIND, TOWER_MIN_M};
use super::layout::{BlockKind, City, Street, AVENUE_WIDTH};
use super::raster::{facade_map, Maps, FLAG_OUTLINE, FLAG_PARAPET, PARAPET_M, ROOF_ROUGHNESS_M};
use super::shapes::Shape;
use super::*;
use crate::facade::FACADE_STYLES;
use std::collections::HashMap;
use std::sync::OnceLock;
use std::time::Instant;
/// The default city, built once for all tests.
fn city() -> &'static Scene {
    static SCENE: OnceLock<Scene> = OnceLock::new();
    SCENE.get_or_init(|| default_city().unwrap())
}

/// The default city's layout and maps.
fn layout() -> &'static (City, Maps) {
    static LAYOUT: OnceLock<(City, Maps)> = OnceLock::new();
    LAYOUT.get_or_init(|| {
        let city = City::generate(DEFAULT_SEED);
        let maps = Maps::rasterise(&city);
        (city, maps)
    })
}

#[test]
fn generation_is_quick() {
    let start = Instant::now();
    let scene = city_scene(DEFAULT_SEED, None).unwrap();
    let ms = start.elapsed().as_secs_f64() * 1e3;
    let (h, t) = (&scene.heightfield, &scene.texture);
    eprintln!(
        "city: {}x{} heightmap, {}x{} texture and facade map generated in {ms:.0} ms",
        h.width(),
        h.height(),
        t.width(),
        t.height()
    );
    // Generous: a loaded test machine must not fail this; it is ~0.15 s unloaded.
    assert!(ms < 10_000.0, "{ms} ms");
}

#[test]
fn same_seed_same_city_other_seed_other_city() {
    let (a, b, c) = (city_scene(7, None).unwrap(), city_scene(7, None).unwrap(), city_scene(8, None).unwrap());
    assert_eq!(a.heightfield, b.heightfield);
    assert_eq!(a.texture, b.texture);
    assert_eq!(a.facade_map, b.facade_map);
    assert_ne!(a.heightfield, c.heightfield);
    assert_ne!(a.texture, c.texture);
    assert_ne!(a.heightfield, city().heightfield);
}

#[test]
fn the_city_is_a_square_kilometre_at_one_texel_per_metre() {
    let scene = city();
    assert_eq!(scene.name, "city");
    assert_eq!(scene.attribution, None);
    assert_eq!((scene.heightfield.width(), scene.heightfield.height()), (1024, 1024));
    assert_eq!((scene.texture.width(), scene.texture.height()), (COLOR_SIDE, COLOR_SIDE));
    let facade = scene.facade_map.as_ref().unwrap();
    assert_eq!((facade.width(), facade.height()), (1024, 1024));
    assert_eq!(scene.base.min, Vec2::splat(-512.0));
    assert_eq!(scene.base.max, Vec2::splat(512.0));
    assert_eq!(scene.height_scale(), DEFAULT_HEIGHT_SCALE);
    let tall = city_scene(DEFAULT_SEED, Some(300.0)).unwrap();
    assert_eq!(tall.height_scale(), 300.0);
    assert_eq!(tall.heightfield, scene.heightfield);
    assert!(city_scene(DEFAULT_SEED, Some(0.0)).is_err());
    assert!(city_scene(DEFAULT_SEED, Some(f32::NAN)).is_err());
}

#[test]
fn a_few_towers_stand_among_mostly_low_buildings() {
    let scene = city();
    let (city, maps) = layout();
    // Each building's highest texel, in metres, read back from the scene.
    let mut top: HashMap<u32, f32> = HashMap::new();
    for (&o, &v) in maps.owner.iter().zip(scene.heightfield.values()) {
        if o != 0 {
            let t = top.entry(o).or_insert(0.0);
            *t = t.max(v * scene.height_scale());
        }
    }
    let towers = top.values().filter(|&&t| t > TOWER_MIN_M).count();
    let max = top.values().copied().fold(0.0, f32::max);
    let low = city.buildings.iter().filter(|b| b.roof_height() / b.storey < 8.5).count();
    let parks = city.blocks.iter().filter(|b| matches!(b.1, BlockKind::Park { .. })).count();
    let merged = city.blocks.iter().filter(|b| b.0.w() > 130 || b.0.h() > 130).count();
    eprintln!(
        "city: {} blocks ({merged} merged, {parks} parks), {} buildings, {towers} towers, {low} of 8 storeys or \
         fewer, tallest {max:.1} m",
        city.blocks.len(),
        top.len(),
    );
    assert_eq!(top.len(), city.buildings.len(), "every building stands on the map");
    assert!((3..=10).contains(&towers), "{towers}");
    assert!(city.buildings.iter().filter(|b| b.tower).all(|b| b.top() > TOWER_MIN_M && b.top() < 150.0));
    assert!(max > 120.0 && max < DEFAULT_HEIGHT_SCALE, "{max}");
    assert!(low as f32 >= 0.8 * city.buildings.len() as f32, "{low} of {}", city.buildings.len());
    assert!(city.buildings.len() > 500, "{}", city.buildings.len());
    assert!(parks == 2 && city.blocks.iter().any(|b| b.1 == BlockKind::Plaza));
    // Storeys are 3-4 m on low buildings, and whole decimetres.
    for b in &city.buildings {
        let dm = b.storey * 10.0;
        assert!((30.0..=42.0).contains(&dm) && (dm - dm.round()).abs() < 1e-3, "{}", b.storey);
    }
}

#[test]
fn footprints_and_roofs_are_varied() {
    let (city, _) = layout();
    let parts = || city.buildings.iter().flat_map(|b| &b.parts);
    let count = |f: &dyn Fn(&Part) -> bool| parts().filter(|p| f(p)).count();
    let minus = count(&|p| matches!(p.shape, Shape::Minus(..)));
    let gables = count(&|p| matches!(p.roof, Roof::Gable { .. }));
    let sheds = count(&|p| matches!(p.roof, Roof::Shed { .. }));
    let plant_rooms = count(&|p| p.roof == Roof::Structure);
    let round = city.buildings.iter().filter(|b| b.tower && matches!(b.parts[0].shape, Shape::Disc { .. })).count();
    let stepped = city
        .buildings
        .iter()
        .filter(|b| b.tower && matches!(b.parts[0].shape, Shape::Rect(_)) && b.parts.len() > 2)
        .count();
    let two_part = city
        .buildings
        .iter()
        .filter(|b| !b.tower && b.parts.iter().filter(|p| p.roof == Roof::Flat).count() > 1)
        .count();
    eprintln!(
        "city: {minus} L-shaped or courtyard parts, {two_part} two-part buildings, {gables} gable and {sheds} shed \
         roofs, {plant_rooms} plant rooms, {round} round and {stepped} stepped towers"
    );
    assert!(minus > 20 && gables > 5 && sheds > 0 && plant_rooms > 20 && two_part > 5, "too little variety");
    assert!(round > 0 && stepped > 0, "{round} round, {stepped} stepped");
}

#[test]
fn flat_roofs_are_rough_with_parapets() {
    let scene = city();
    let (_, maps) = layout();
    let h = |i: usize| scene.heightfield.values()[i] * scene.height_scale();
    let mut inner = 0;
    for k in 0..maps.owner.len() {
        if maps.roof[k] & ROOF_KIND != ROOF_FLAT {
            continue;
        }
        if maps.flags[k] & FLAG_PARAPET != 0 {
            assert!((h(k) - maps.level[k] - PARAPET_M).abs() < 1e-3);
        } else {
            let below = maps.level[k] - h(k);
            assert!((0.0..=ROOF_ROUGHNESS_M + 1e-3).contains(&below), "{below}");
            inner += 1;
        }
        // Every flat roof texel on a building's outline is a parapet.
        if maps.flags[k] & FLAG_OUTLINE != 0 {
            assert!(maps.flags[k] & FLAG_PARAPET != 0);
        }
    }
    assert!(inner > 100_000);
    // Roughness: neighbouring roof texels differ, by less than the roughness.
    let k = (0..maps.owner.len())
        .find(|&k| {
            maps.roof[k] == ROOF_FLAT
                && maps.flags[k] == 0
                && maps.flags[k + 1] == 0
                && maps.owner[k + 1] == maps.owner[k]
                && maps.level[k + 1] == maps.level[k]
        })
        .unwrap();
    assert!(h(k) != h(k + 1) && (h(k) - h(k + 1)).abs() < ROOF_ROUGHNESS_M);
}

#[test]
fn avenues_are_ground_from_edge_to_edge() {
    let scene = city();
    let (city, _) = layout();
    let h = &scene.heightfield;
    let inside = |s: &&Street| s.avenue && s.end() <= SIDE;
    let (xs, ys): (Vec<_>, Vec<_>) =
        (city.x_streets.iter().filter(inside).collect(), city.y_streets.iter().filter(inside).collect());
    assert!(!xs.is_empty() && !ys.is_empty());
    for s in xs {
        assert_eq!(s.width, AVENUE_WIDTH);
        for i in s.start..s.end() {
            assert!((0..HEIGHT_SIDE).all(|j| h.at(i as u32, j) == 0.0), "column {i}");
        }
    }
    for s in ys {
        for j in s.start..s.end() {
            assert!((0..HEIGHT_SIDE).all(|i| h.at(i, j as u32) == 0.0), "row {j}");
        }
    }
}

#[test]
fn the_facade_map_marks_exactly_the_buildings() {
    let scene = city();
    let facade = scene.facade_map.as_ref().unwrap();
    let mut styles = [0usize; 256];
    for (f, &v) in facade.texels().iter().zip(scene.heightfield.values()) {
        assert_eq!(f[3], 255);
        assert_eq!(f[0] != 0, v > 0.0, "{f:?} at height {v}");
        if f[0] != 0 {
            assert!((1..=FACADE_STYLES as u8).contains(&f[0]), "{f:?}");
            assert!((25..=60).contains(&f[1]), "{f:?}");
            assert!(f[2] >= 1, "{f:?}");
            styles[f[0] as usize] += 1;
        } else {
            assert_eq!(f, &[0, 0, 0, 255]);
        }
    }
    assert!(styles[1..=FACADE_STYLES as usize].iter().all(|&n| n > 0), "every style is used: {styles:?}");
    // The storeys a texel spans match its roof: levels x storey height is within
    // half a storey of the texel's height.
    for (f, &v) in facade.texels().iter().zip(scene.heightfield.values()) {
        if f[0] != 0 {
            let (storey, levels, h) = (f[1] as f32 / 10.0, f[2] as f32, v * scene.height_scale());
            assert!((levels * storey - h).abs() <= 0.5 * storey + PARAPET_M + 0.1, "{f:?} at {h} m");
        }
    }
}

/// FNV-1a, 64 bits: a stable fingerprint of a map's bytes.
fn fingerprint(bytes: impl Iterator<Item = u8>) -> u64 {
    bytes.fold(0xcbf2_9ce4_8422_2325, |h, b| (h ^ b as u64).wrapping_mul(0x100_0000_01b3))
}

/// The default city is pinned: these fingerprints were taken before the generator
/// was reorganised (issue 8), so a refactor that changes one texel fails here.
/// Change them only with a change that means to alter the city, and say so.
#[test]
fn the_default_city_is_pinned() {
    let scene = city();
    let height = fingerprint(scene.heightfield.values().iter().flat_map(|v| v.to_bits().to_le_bytes()));
    let texture = fingerprint(scene.texture.texels().iter().flatten().copied());
    let facade = scene.facade_map.as_ref().unwrap().texels();
    // The facade map's storey heights, levels and alpha; its styles are pinned below.
    let storeys = fingerprint(facade.iter().flat_map(|t| [t[1], t[2], t[3]]));
    let all = fingerprint(facade.iter().flatten().copied());
    assert_eq!(height, 0x7d2c_1129_e3e7_4c11, "heightfield {height:#018x}");
    assert_eq!(texture, 0x713c_ab25_0c3d_d7fb, "texture {texture:#018x}");
    assert_eq!(storeys, 0x6f65_7505_9252_cd9c, "facade storeys and levels {storeys:#018x}");
    // Before issue 8 the atlas had four styles (fingerprint 0xe422_b0d7_3cb5_b705);
    // with eight, low buildings draw from all eight: only the R channel changed.
    assert_eq!(all, 0x769a_d4e4_7905_906d, "facade map {all:#018x}");
}

#[test]
fn any_seed_builds_a_valid_city() {
    for seed in [0, 1, 0xdead_beef, u64::MAX] {
        let city = City::generate(seed);
        let maps = Maps::rasterise(&city);
        assert!(maps.heights.iter().all(|h| (0.0..DEFAULT_HEIGHT_SCALE).contains(h)), "seed {seed}");
        assert!(city.buildings.iter().filter(|b| b.tower).count() >= 3, "seed {seed}");
        assert!(facade_map(&city, &maps, Vec::new()).is_ok());
    }
}
