use super::*;

fn tri(z: f32) -> Vec<Vec3> {
    vec![Vec3::new(0.0, 0.0, z), Vec3::new(1.0, 0.0, z), Vec3::new(0.0, 1.0, z)]
}

#[test]
fn a_model_keeps_its_triangles_and_drops_degenerate_ones() {
    let mut positions = tri(1.0);
    positions.extend([Vec3::ZERO, Vec3::X, Vec3::X * 2.0]);
    let m = Model::new("a.glb", positions, vec![[255, 0, 0, 255], [0, 255, 0, 255]]).unwrap();
    assert_eq!(m.triangle_count(), 1);
    assert_eq!(m.colors(), &[[255, 0, 0, 255]]);
    assert_eq!(m.normal(0), Vec3::Z);
    assert_eq!(m.bounds(), (Vec3::new(0.0, 0.0, 1.0), Vec3::new(1.0, 1.0, 1.0)));
}

#[test]
fn bad_models_are_errors_naming_the_file() {
    let cases = [
        (Vec::new(), Vec::new(), "no triangle"),
        (tri(0.0), vec![], "whole triangles"),
        (vec![Vec3::ZERO, Vec3::X, Vec3::new(f32::NAN, 0.0, 0.0)], vec![[0; 4]], "not finite"),
        (vec![Vec3::ZERO, Vec3::X, Vec3::new(0.0, 1e9, 0.0)], vec![[0; 4]], "beyond"),
        (vec![Vec3::ZERO, Vec3::X, Vec3::X], vec![[0; 4]], "no triangle"),
    ];
    for (positions, colors, expected) in cases {
        let e = Model::new("dir/car.glb", positions, colors).unwrap_err().to_string();
        assert!(e.contains("dir/car.glb") && e.contains(expected), "{e}");
    }
}

#[test]
fn placements_parse_and_bad_ones_are_errors() {
    let p = ModelPlacement::parse("car.glb").unwrap();
    assert_eq!((p.path.to_str().unwrap(), p.position, p.scale), ("car.glb", None, 1.0));
    let p = ModelPlacement::parse("cars/car.glb@10,-20.5,0").unwrap();
    assert_eq!(
        (p.path.to_str().unwrap(), p.position, p.scale),
        ("cars/car.glb", Some(Vec3::new(10.0, -20.5, 0.0)), 1.0)
    );
    let p = ModelPlacement::parse("a@b.glb@1,2,3,0.5").unwrap();
    assert_eq!((p.path.to_str().unwrap(), p.scale), ("a@b.glb", 0.5));
    // An '@' that is not followed by numbers is part of the name.
    assert_eq!(ModelPlacement::parse("me@home.glb").unwrap().path.to_str().unwrap(), "me@home.glb");
    for bad in [
        "",
        "car.glb@1,2",
        "car.glb@1,x,3",
        "car.glb@1,2,3,0",
        "car.glb@1,2,3,-1",
        "@1,2,3",
        "car.glb@1,2,nan",
        "car.glb@1,2,3,4,5",
    ] {
        let e = ModelPlacement::parse(bad).unwrap_err().to_string();
        assert!(e.contains("--model"), "{bad}: {e}");
    }
}
