//! Group 0: the one bind group layout every method, the models and the sky read (see
//! `shaders/shared/common.wgsl`), its colour sampler, and the bind group of a scene's
//! resources.

/// The layout and the sampler of group 0, built once per renderer.
pub(crate) struct SceneBindings {
    /// The bind group layout ([`bind_group_layout_entries`]).
    pub(crate) layout: wgpu::BindGroupLayout,
    /// Group 1 of `hybrid`'s walk (`shaders/hybrid.wgsl`): the hit target the mesh
    /// pass left, read texel by texel.
    pub(crate) mesh_hits: wgpu::BindGroupLayout,
    /// Group 1 of `protruded-exact`'s beams pass (`shaders/shared/beam.wgsl`): the
    /// blocks' starts it writes (binding 1).
    pub(crate) beams_write: wgpu::BindGroupLayout,
    /// Group 1 of `protruded-exact`'s pixels after that pass: the starts they read
    /// (binding 2).
    pub(crate) beams_read: wgpu::BindGroupLayout,
    /// The colour texture's sampler (binding 3).
    pub(crate) sampler: wgpu::Sampler,
}

/// What a scene binds, by binding number.
pub(crate) struct BoundResources<'a> {
    /// 0: the frame's uniforms.
    pub(crate) uniforms: &'a wgpu::Buffer,
    /// 1: the heightmap's layers, each tile's maximum pyramid beside its heights.
    pub(crate) heightmap: &'a wgpu::TextureView,
    /// 2: the colour texture's layers.
    pub(crate) color: &'a wgpu::TextureView,
    /// 4: the distance field (a placeholder for every method but `distance`).
    pub(crate) distance: &'a wgpu::TextureView,
    /// 5: the facade atlas.
    pub(crate) facade: &'a wgpu::TextureView,
    /// 6: the facade map's layers.
    pub(crate) facade_map: &'a wgpu::TextureView,
    /// 7: the scene's tile grids.
    pub(crate) tiles: &'a wgpu::Buffer,
    /// 9: the tile table of a streamed tileset (a 1x1 placeholder otherwise).
    pub(crate) tile_table: &'a wgpu::TextureView,
}

impl SceneBindings {
    /// The layout and the sampler on `device`.
    pub(crate) fn new(device: &wgpu::Device) -> Self {
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("scene"),
            entries: &bind_group_layout_entries(),
        });
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("colour"),
            address_mode_u: wgpu::AddressMode::ClampToEdge,
            address_mode_v: wgpu::AddressMode::ClampToEdge,
            address_mode_w: wgpu::AddressMode::ClampToEdge,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            // Trilinear between the mip levels of the filtered lookups (surface_color in shared/common.wgsl);
            // the unfiltered ones ask for level 0 and read it alone.
            mipmap_filter: wgpu::MipmapFilterMode::Linear,
            ..Default::default()
        });
        let mesh_hits = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("mesh hits"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Uint,
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled: false,
                },
                count: None,
            }],
        });
        let beams = |binding, read_only, visibility| {
            device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("beams"),
                entries: &[wgpu::BindGroupLayoutEntry {
                    binding,
                    visibility,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Storage { read_only },
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                }],
            })
        };
        SceneBindings {
            layout,
            mesh_hits,
            beams_write: beams(1, false, wgpu::ShaderStages::COMPUTE),
            beams_read: beams(2, true, wgpu::ShaderStages::FRAGMENT),
            sampler,
        }
    }

    /// The bind groups of the beams pass (writing `starts`) and of the pixels after it
    /// (reading them).
    pub(crate) fn beams_groups(&self, device: &wgpu::Device, starts: &wgpu::Buffer) -> [wgpu::BindGroup; 2] {
        [(&self.beams_write, 1), (&self.beams_read, 2)].map(|(layout, binding)| {
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("beams"),
                layout,
                entries: &[wgpu::BindGroupEntry { binding, resource: starts.as_entire_binding() }],
            })
        })
    }

    /// The bind group of `hybrid`'s group 1: the mesh pass's hits, `hits`.
    pub(crate) fn mesh_hits_group(&self, device: &wgpu::Device, hits: &wgpu::TextureView) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("mesh hits"),
            layout: &self.mesh_hits,
            entries: &[wgpu::BindGroupEntry { binding: 0, resource: wgpu::BindingResource::TextureView(hits) }],
        })
    }

    /// The bind group of `r`, with this layout and sampler.
    pub(crate) fn bind_group(&self, device: &wgpu::Device, r: &BoundResources) -> wgpu::BindGroup {
        let view = wgpu::BindingResource::TextureView;
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("scene"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: r.uniforms.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: view(r.heightmap) },
                wgpu::BindGroupEntry { binding: 2, resource: view(r.color) },
                wgpu::BindGroupEntry { binding: 3, resource: wgpu::BindingResource::Sampler(&self.sampler) },
                wgpu::BindGroupEntry { binding: 4, resource: view(r.distance) },
                wgpu::BindGroupEntry { binding: 5, resource: view(r.facade) },
                wgpu::BindGroupEntry { binding: 6, resource: view(r.facade_map) },
                wgpu::BindGroupEntry { binding: 7, resource: r.tiles.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 9, resource: view(r.tile_table) },
            ],
        })
    }
}

/// The entries of the one bind group layout every method reads (group 0; see
/// `shaders/shared/common.wgsl`). Public so that other front ends (the web page's
/// exporter) describe the same layout rather than a copy of it.
pub fn bind_group_layout_entries() -> Vec<wgpu::BindGroupLayoutEntry> {
    // What protruded-exact's walks read (the uniforms, the heightmap with its pyramid,
    // the tile grids, the tile table) is read by the volume proxy's vertex stage and
    // by the beams' compute pass too (shaders/shared/beam.wgsl).
    let walked = wgpu::ShaderStages::VERTEX_FRAGMENT | wgpu::ShaderStages::COMPUTE;
    let tex_entry = |binding, filterable, view_dimension| wgpu::BindGroupLayoutEntry {
        binding,
        visibility: if binding == 1 { walked } else { wgpu::ShaderStages::FRAGMENT },
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable },
            view_dimension,
            multisampled: false,
        },
        count: None,
    };
    // The frame's uniforms (0) and the scene's tile grids (7).
    let uniform_entry = |binding| wgpu::BindGroupLayoutEntry {
        binding,
        visibility: walked,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    };
    use wgpu::TextureViewDimension::{D2Array, D2, D3};
    vec![
        uniform_entry(0),
        tex_entry(1, false, D2Array),
        tex_entry(2, true, D2Array),
        wgpu::BindGroupLayoutEntry {
            binding: 3,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
            count: None,
        },
        tex_entry(4, true, D3),
        tex_entry(5, true, D2),
        tex_entry(6, false, D2Array),
        uniform_entry(7),
        // (8 held the maximum pyramid until it moved into the heightmap's layers.)
        // The tile table's entries are 32-bit words (slot and level), read by the
        // walks where the scene is streamed.
        wgpu::BindGroupLayoutEntry {
            visibility: walked,
            ty: wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Uint,
                view_dimension: D2,
                multisampled: false,
            },
            ..tex_entry(9, false, D2)
        },
    ]
}
