//! Every WGSL entry point is parsed and validated by naga, through the same import
//! resolver the renderer uses at run time, and the uniform blocks' layouts are
//! compared with the Rust structs'.

use crate::shaders;
use crate::uniforms::{FrameUniforms, SceneTiles};
use protrude::Method;

fn module_of(file: &str) -> (String, naga::Module, naga::valid::ModuleInfo) {
    let source = shaders::resolve(file).unwrap_or_else(|e| panic!("{file}: {e}"));
    let module = naga::front::wgsl::parse_str(&source)
        .unwrap_or_else(|e| panic!("{file} does not parse:\n{}", e.emit_to_string(&source)));
    // No extra capabilities: what a WebGPU browser accepts.
    let info = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::empty())
        .validate(&module)
        .unwrap_or_else(|e| panic!("{file} does not validate:\n{}", e.emit_to_string(&source)));
    (source, module, info)
}

#[test]
fn every_method_shader_validates_with_its_entry_points_and_constants() {
    for &method in Method::ALL {
        let shader = shaders::method_shader(method);
        let (source, module, info) = module_of(shader.file);
        let stage_of = |name: &str| module.entry_points.iter().find(|e| e.name == name).map(|e| e.stage);
        let mut stages =
            vec![(naga::ShaderStage::Vertex, shader.vertex), (naga::ShaderStage::Fragment, shader.fragment)];
        if let Some((v, f)) = shader.aux {
            stages.extend([(naga::ShaderStage::Vertex, v), (naga::ShaderStage::Fragment, f)]);
        }
        let mut constants = naga::back::PipelineConstants::default();
        for (name, value) in shader.constants {
            assert!(
                module.overrides.iter().any(|(_, o)| o.name.as_deref() == Some(*name)),
                "{method}: {} has no override {name}",
                shader.file
            );
            constants.insert(name.to_string(), *value);
        }
        for (stage, name) in stages {
            assert_eq!(stage_of(name), Some(stage), "{method}: {} lacks {stage:?} entry {name}", shader.file);
            // Specialise as the pipelines will (crate::pipelines::Specialisation: every
            // light and filter), and validate the result again.
            for light in 0..4u32 {
                for filter in 0..2u32 {
                    for streamed in [false, true] {
                        let mut constants = constants.clone();
                        constants.insert("LIGHT_OF_PIPELINE".into(), f64::from(light));
                        constants.insert("FILTER_OF_PIPELINE".into(), f64::from(filter));
                        constants.insert("STREAMED".into(), f64::from(u8::from(streamed)));
                        if let Err(e) = naga::back::pipeline_constants::process_overrides(
                            &module,
                            &info,
                            Some((stage, name)),
                            &constants,
                        ) {
                            panic!(
                                "{method}: {name} with {:?}, light {light}, filter {filter}, streamed {streamed}: \
                                 {e:?}\n{source}",
                                shader.constants
                            );
                        }
                    }
                }
            }
        }
    }
}

#[test]
fn every_shader_file_validates_on_its_own() {
    // Shared files must also be valid modules once their imports are resolved, so a
    // reader can lift one into another engine.
    for file in shaders::file_names() {
        module_of(file);
    }
}

#[test]
fn uniform_layout_matches_wgsl() {
    let (_, module, _) = module_of("shared/common.wgsl");
    let (_, ty) = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some("FrameUniforms"))
        .expect("FrameUniforms is declared in common.wgsl");
    let naga::TypeInner::Struct { members, span } = &ty.inner else { panic!("FrameUniforms is not a struct") };
    assert_eq!(*span as usize, std::mem::size_of::<FrameUniforms>(), "struct size");
    let rust_offsets = [
        ("view_proj", std::mem::offset_of!(FrameUniforms, view_proj)),
        ("ray_x", std::mem::offset_of!(FrameUniforms, ray_x)),
        ("ray_y", std::mem::offset_of!(FrameUniforms, ray_y)),
        ("ray_0", std::mem::offset_of!(FrameUniforms, ray_0)),
        ("eye", std::mem::offset_of!(FrameUniforms, eye)),
        ("base_min", std::mem::offset_of!(FrameUniforms, base_min)),
        ("base_max", std::mem::offset_of!(FrameUniforms, base_max)),
        ("draw_min", std::mem::offset_of!(FrameUniforms, draw_min)),
        ("draw_max", std::mem::offset_of!(FrameUniforms, draw_max)),
        ("facade_panel", std::mem::offset_of!(FrameUniforms, facade_panel)),
        ("viewport", std::mem::offset_of!(FrameUniforms, viewport)),
        ("height_scale", std::mem::offset_of!(FrameUniforms, height_scale)),
        ("linear_steps", std::mem::offset_of!(FrameUniforms, linear_steps)),
        ("binary_steps", std::mem::offset_of!(FrameUniforms, binary_steps)),
        ("delta", std::mem::offset_of!(FrameUniforms, delta)),
        ("aux_edges", std::mem::offset_of!(FrameUniforms, aux_edges)),
        ("facade_styles", std::mem::offset_of!(FrameUniforms, facade_styles)),
        ("repeat_textures", std::mem::offset_of!(FrameUniforms, repeat_textures)),
        ("min_wall_step", std::mem::offset_of!(FrameUniforms, min_wall_step)),
        ("iteration_cap", std::mem::offset_of!(FrameUniforms, iteration_cap)),
        ("debug_iterations", std::mem::offset_of!(FrameUniforms, debug_iterations)),
        ("debug_scale", std::mem::offset_of!(FrameUniforms, debug_scale)),
        ("tile_bounds", std::mem::offset_of!(FrameUniforms, tile_bounds)),
        ("sun", std::mem::offset_of!(FrameUniforms, sun)),
        ("light", std::mem::offset_of!(FrameUniforms, light)),
        ("volume_top", std::mem::offset_of!(FrameUniforms, volume_top)),
        ("texture_filter", std::mem::offset_of!(FrameUniforms, texture_filter)),
        ("debug_method", std::mem::offset_of!(FrameUniforms, debug_method)),
        ("walk_box", std::mem::offset_of!(FrameUniforms, walk_box)),
        ("walk_top", std::mem::offset_of!(FrameUniforms, walk_top)),
        ("_walk_pad0", std::mem::offset_of!(FrameUniforms, _walk_pad)),
        ("_walk_pad1", std::mem::offset_of!(FrameUniforms, _walk_pad) + 4),
        ("_walk_pad2", std::mem::offset_of!(FrameUniforms, _walk_pad) + 8),
        ("mesh_tiles", std::mem::offset_of!(FrameUniforms, mesh_tiles)),
    ];
    assert_eq!(members.len(), rust_offsets.len(), "member count");
    for (member, (name, offset)) in members.iter().zip(rust_offsets) {
        assert_eq!(member.name.as_deref(), Some(name), "member order");
        assert_eq!(member.offset as usize, offset, "offset of {name}");
    }
}

/// The module of a resolved shader file and the initialiser of its `const` `name`.
fn const_init(file: &str, name: &str) -> (naga::Module, naga::Handle<naga::Expression>) {
    let (_, module, _) = module_of(file);
    let init = module
        .constants
        .iter()
        .find(|(_, c)| c.name.as_deref() == Some(name))
        .map(|(_, c)| c.init)
        .unwrap_or_else(|| panic!("{file} declares no {name}"));
    (module, init)
}

/// The value of a `const` of integer type declared in a resolved shader file.
pub(crate) fn const_u32(file: &str, name: &str) -> u32 {
    let (module, init) = const_init(file, name);
    match module.global_expressions[init] {
        naga::Expression::Literal(naga::Literal::U32(v)) => v,
        naga::Expression::Literal(naga::Literal::F32(v)) => v as u32,
        ref e => panic!("{name} is {e:?}"),
    }
}

#[test]
fn shader_constants_match_the_rust_definitions() {
    use protrude::facade::{ATLAS_STYLE_COLUMNS, FACADE_PANEL_TEXELS};
    assert_eq!(const_u32("shared/facade.wgsl", "FACADE_PANEL_TEXELS"), FACADE_PANEL_TEXELS);
    assert_eq!(const_u32("shared/facade.wgsl", "ATLAS_STYLE_COLUMNS"), ATLAS_STYLE_COLUMNS);
    assert_eq!(const_u32("shared/common.wgsl", "COLOR_APRON"), crate::mips::COLOR_APRON);
    for (name, class) in [
        ("CLASS_BACKGROUND", protrude::PixelClass::Background),
        ("CLASS_GROUND", protrude::PixelClass::Ground),
        ("CLASS_PROTRUSION", protrude::PixelClass::Protrusion),
        ("CLASS_WALL", protrude::PixelClass::Wall),
    ] {
        assert_eq!(const_u32("shared/common.wgsl", name), class as u32, "{name}");
    }
}

#[test]
fn scene_tiles_layout_matches_wgsl() {
    let (_, module, _) = module_of("shared/common.wgsl");
    let struct_of = |name: &str| {
        let (_, ty) = module.types.iter().find(|(_, t)| t.name.as_deref() == Some(name)).expect(name);
        match &ty.inner {
            naga::TypeInner::Struct { members, span } => (members.clone(), *span as usize),
            _ => panic!("{name} is not a struct"),
        }
    };
    let (members, span) = struct_of("SceneTiles");
    assert_eq!(span, std::mem::size_of::<SceneTiles>(), "SceneTiles size");
    let offsets = [
        ("height", std::mem::offset_of!(SceneTiles, height)),
        ("color", std::mem::offset_of!(SceneTiles, color)),
        ("facade", std::mem::offset_of!(SceneTiles, facade)),
        ("height_levels", std::mem::offset_of!(SceneTiles, height_levels)),
    ];
    // The padding after the last named member.
    let members: Vec<_> = members.into_iter().filter(|m| !m.name.as_deref().unwrap_or("").starts_with('_')).collect();
    assert_eq!(members.len(), offsets.len());
    for (member, (name, offset)) in members.iter().zip(offsets) {
        assert_eq!((member.name.as_deref(), member.offset as usize), (Some(name), offset));
    }
    let (members, span) = struct_of("TileLayout");
    assert_eq!(span, std::mem::size_of::<crate::tiles::TileLayout>(), "TileLayout size");
    let names: Vec<_> = members.iter().map(|m| (m.name.clone().unwrap(), m.offset)).collect();
    assert_eq!(names, [("size".to_string(), 0), ("tile".to_string(), 8)]);
}

/// The value of a `const` of type `vec3<f32>` (or `f32`, as one component) declared
/// in a resolved shader file.
fn const_f32s(file: &str, name: &str) -> Vec<f32> {
    let (module, init) = const_init(file, name);
    let literal = |e: naga::Handle<naga::Expression>| match module.global_expressions[e] {
        naga::Expression::Literal(naga::Literal::F32(v)) => v,
        naga::Expression::Literal(naga::Literal::AbstractFloat(v)) => v as f32,
        ref e => panic!("{name}: {e:?} is not a float literal"),
    };
    match &module.global_expressions[init] {
        naga::Expression::Compose { components, .. } => components.iter().map(|&e| literal(e)).collect(),
        _ => vec![literal(init)],
    }
}

#[test]
fn light_constants_match_protrude_light() {
    use protrude::light;
    let common = "shared/common.wgsl";
    let colours = "shared/light.wgsl";
    for (name, rust) in [
        ("SUN_COLOR", light::SUN_COLOR),
        ("SKY_AMBIENT", light::SKY_AMBIENT),
        ("BOUNCE_AMBIENT", light::BOUNCE_AMBIENT),
        ("SKY_HORIZON", light::SKY_HORIZON),
        ("SKY_ZENITH", light::SKY_ZENITH),
        ("SKY_BELOW", light::SKY_BELOW),
        ("SUN_GLOW", light::SUN_GLOW),
    ] {
        assert_eq!(const_f32s(colours, name), rust.to_vec(), "{name}");
    }
    let shadow = "shared/shadow.wgsl";
    assert_eq!(const_f32s(shadow, "SHADOW_OFFSET_TEXELS"), [light::SHADOW_OFFSET_TEXELS]);
    assert_eq!(const_f32s(shadow, "SHADOW_OFFSET_HEIGHT"), [light::SHADOW_OFFSET_HEIGHT]);
    assert_eq!(const_u32(common, "SHADOW_BIT"), u32::from(crate::targets::SHADOW_BIT));
}
