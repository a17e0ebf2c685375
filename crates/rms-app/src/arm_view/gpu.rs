//! The arm view's wgpu renderer: one shader module, one pipeline per shape kind, one
//! uniform buffer and one instance buffer, created once and kept in egui_wgpu's callback
//! resources; each frame uploads the [`Scene`] and draws each kind with one instanced call.

use super::scene::{Camera, Instance, Scene};
use eframe::egui_wgpu::{self, wgpu};
use wgpu::util::DeviceExt;

/// The view's uniforms, as the shader reads them (32 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Uniforms {
    /// World point at the view's centre, m.
    pub centre: [f32; 2],
    /// Half the view's size, physical px.
    pub half_px: [f32; 2],
    /// Physical pixels per metre.
    pub px_per_m: f32,
    /// 1 when the target format is sRGB (the shader then writes linear colour).
    pub linear_out: f32,
    pad: [f32; 2],
}

impl Uniforms {
    /// The uniforms for `camera` (in logical points) over a view of `size` points, drawn at
    /// `pixels_per_point`, into a target of `format`.
    pub fn new(camera: &Camera, size: [f32; 2], pixels_per_point: f32, format: wgpu::TextureFormat) -> Self {
        Self {
            centre: [camera.centre[0] as f32, camera.centre[1] as f32],
            half_px: [0.5 * size[0] * pixels_per_point, 0.5 * size[1] * pixels_per_point],
            px_per_m: camera.px_per_m as f32 * pixels_per_point,
            linear_out: if format.is_srgb() { 1.0 } else { 0.0 },
            pad: [0.0; 2],
        }
    }
}

/// Shape kinds in drawing order, by their shader entry points.
const KINDS: [(&str, &str); 4] =
    [("vs_grid", "fs_grid"), ("vs_box", "fs_box"), ("vs_capsule", "fs_capsule"), ("vs_disc", "fs_disc")];

/// Instances the buffer holds before it has to grow.
const INITIAL_CAPACITY: usize = 4096;

/// GPU resources of the arm view.
pub struct ArmRenderer {
    format: wgpu::TextureFormat,
    pipelines: Vec<wgpu::RenderPipeline>,
    uniforms: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    instances: wgpu::Buffer,
    capacity: usize,
    /// Instance count of each kind in the last upload.
    counts: [u32; 4],
}

impl ArmRenderer {
    /// Creates the pipelines for a colour target of `format` (single-sampled, no depth, as
    /// egui's own pass).
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Self {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("arm view shapes"),
            source: wgpu::ShaderSource::Wgsl(include_str!("shapes.wgsl").into()),
        });
        let uniforms = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("arm view uniforms"),
            contents: bytemuck::bytes_of(&Uniforms::new(
                &Camera { centre: [0.0; 2], px_per_m: 1.0 },
                [1.0, 1.0],
                1.0,
                format,
            )),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("arm view"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: wgpu::BufferSize::new(size_of::<Uniforms>() as u64),
                },
                count: None,
            }],
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("arm view"),
            layout: &layout,
            entries: &[wgpu::BindGroupEntry { binding: 0, resource: uniforms.as_entire_binding() }],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("arm view"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let attributes = wgpu::vertex_attr_array![
            0 => Float32x2, 1 => Float32x2, 2 => Float32x2, 3 => Float32x2, 4 => Float32x4, 5 => Float32x4
        ];
        let buffers = [Some(wgpu::VertexBufferLayout {
            array_stride: size_of::<Instance>() as u64,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: &attributes,
        })];
        let pipelines = KINDS
            .iter()
            .map(|(vs, fs)| {
                device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                    label: Some(vs),
                    layout: Some(&pipeline_layout),
                    vertex: wgpu::VertexState {
                        module: &module,
                        entry_point: Some(vs),
                        compilation_options: Default::default(),
                        buffers: &buffers,
                    },
                    primitive: wgpu::PrimitiveState::default(),
                    depth_stencil: None,
                    multisample: wgpu::MultisampleState::default(),
                    fragment: Some(wgpu::FragmentState {
                        module: &module,
                        entry_point: Some(fs),
                        compilation_options: Default::default(),
                        targets: &[Some(wgpu::ColorTargetState {
                            format,
                            blend: Some(wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING),
                            write_mask: wgpu::ColorWrites::ALL,
                        })],
                    }),
                    multiview_mask: None,
                    cache: None,
                })
            })
            .collect();
        let instances = Self::instance_buffer(device, INITIAL_CAPACITY);
        Self {
            format,
            pipelines,
            uniforms,
            bind_group,
            instances,
            capacity: INITIAL_CAPACITY,
            counts: [0; 4],
        }
    }

    fn instance_buffer(device: &wgpu::Device, capacity: usize) -> wgpu::Buffer {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("arm view instances"),
            size: (capacity * size_of::<Instance>()) as u64,
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    }

    /// The colour format the pipelines draw into.
    pub fn format(&self) -> wgpu::TextureFormat {
        self.format
    }

    /// Uploads `scene` and `uniforms` for the next [`ArmRenderer::paint`]; the instance
    /// buffer grows (doubling) only when a scene outgrows it.
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
        uniforms: &Uniforms,
    ) {
        let kinds = scene.kinds();
        let total: usize = kinds.iter().map(|k| k.len()).sum();
        if total > self.capacity {
            self.capacity = total.next_power_of_two();
            self.instances = Self::instance_buffer(device, self.capacity);
        }
        let mut offset = 0u64;
        for (count, kind) in self.counts.iter_mut().zip(kinds) {
            if !kind.is_empty() {
                queue.write_buffer(&self.instances, offset, bytemuck::cast_slice(kind));
            }
            offset += std::mem::size_of_val(kind) as u64;
            *count = kind.len() as u32;
        }
        queue.write_buffer(&self.uniforms, 0, bytemuck::bytes_of(uniforms));
    }

    /// Draws the last prepared scene: one instanced draw call per shape kind.
    pub fn paint(&self, pass: &mut wgpu::RenderPass<'_>) {
        pass.set_bind_group(0, &self.bind_group, &[]);
        let mut offset = 0u64;
        for (pipeline, &count) in self.pipelines.iter().zip(&self.counts) {
            if count > 0 {
                let bytes = u64::from(count) * size_of::<Instance>() as u64;
                pass.set_pipeline(pipeline);
                pass.set_vertex_buffer(0, self.instances.slice(offset..offset + bytes));
                pass.draw(0..6, 0..count);
                offset += bytes;
            }
        }
    }
}

/// One frame of the view, handed to egui_wgpu as a paint callback.
pub struct ArmCallback {
    /// The shapes.
    pub scene: Scene,
    /// The camera, in logical points.
    pub camera: Camera,
    /// The view's size, logical points.
    pub size: [f32; 2],
}

impl egui_wgpu::CallbackTrait for ArmCallback {
    fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        screen: &egui_wgpu::ScreenDescriptor,
        _encoder: &mut wgpu::CommandEncoder,
        resources: &mut egui_wgpu::CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        if let Some(renderer) = resources.get_mut::<ArmRenderer>() {
            let uniforms = Uniforms::new(&self.camera, self.size, screen.pixels_per_point, renderer.format);
            renderer.prepare(device, queue, &self.scene, &uniforms);
        }
        Vec::new()
    }

    fn paint(
        &self,
        _info: eframe::egui::PaintCallbackInfo,
        pass: &mut wgpu::RenderPass<'static>,
        resources: &egui_wgpu::CallbackResources,
    ) {
        if let Some(renderer) = resources.get::<ArmRenderer>() {
            renderer.paint(pass);
        }
    }
}

/// Puts the renderer into `render_state`'s callback resources (once per render state).
pub fn install(render_state: &egui_wgpu::RenderState) {
    let renderer = ArmRenderer::new(&render_state.device, render_state.target_format);
    render_state.renderer.write().callback_resources.insert(renderer);
}
