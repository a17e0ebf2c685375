//! The arm view rendered off-screen (natively, e.g. on lavapipe with no GPU): for the
//! geometry tests and the rendering benchmark. The same [`ArmRenderer`] as in the UI.

use super::gpu::{ArmRenderer, Uniforms};
use super::scene::{Camera, Scene};
use eframe::egui_wgpu::wgpu;

/// A device, a target texture and the renderer.
pub struct Offscreen {
    device: wgpu::Device,
    queue: wgpu::Queue,
    renderer: ArmRenderer,
    target: wgpu::Texture,
    readback: wgpu::Buffer,
    size: [u32; 2],
    /// The adapter's name and backend, for reports.
    pub adapter: String,
}

/// Bytes per row of the readback buffer (rows padded to wgpu's copy alignment).
fn padded_row(width: u32) -> u32 {
    (4 * width).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT
}

impl Offscreen {
    /// A `size` px target of `format` on the first adapter found, software ones (lavapipe,
    /// llvmpipe) first; an error names what is missing.
    pub fn new(size: [u32; 2], format: wgpu::TextureFormat) -> Result<Self, String> {
        // Vulkan first (lavapipe); GL only where no Vulkan adapter is found.
        let mut adapters = Vec::new();
        for backends in [wgpu::Backends::VULKAN, wgpu::Backends::GL] {
            let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
                backends,
                ..wgpu::InstanceDescriptor::new_without_display_handle()
            });
            adapters = pollster::block_on(instance.enumerate_adapters(backends));
            if !adapters.is_empty() {
                break;
            }
        }
        let adapter = adapters
            .iter()
            .min_by_key(|a| match a.get_info().device_type {
                wgpu::DeviceType::Cpu => 0,
                _ => 1,
            })
            .cloned()
            .ok_or("no wgpu adapter: install a Vulkan driver (Debian: mesa-vulkan-drivers, lavapipe)")?;
        let info = adapter.get_info();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("arm view off-screen"),
            required_limits: wgpu::Limits::downlevel_webgl2_defaults().using_resolution(adapter.limits()),
            ..Default::default()
        }))
        .map_err(|e| format!("cannot open {}: {e}", info.name))?;
        let target = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("arm view target"),
            size: wgpu::Extent3d { width: size[0], height: size[1], depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("arm view readback"),
            size: u64::from(padded_row(size[0]) * size[1]),
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let renderer = ArmRenderer::new(&device, format);
        let adapter = format!("{} ({:?})", info.name, info.backend);
        Ok(Self { device, queue, renderer, target, readback, size, adapter })
    }

    /// Records and submits one frame of `scene` seen by `camera` (px per m at one pixel per
    /// point): the CPU side of a frame, as the UI pays it. Returns the submission.
    pub fn submit(&mut self, scene: &Scene, camera: &Camera) -> wgpu::SubmissionIndex {
        let size = [self.size[0] as f32, self.size[1] as f32];
        let uniforms = Uniforms::new(camera, size, 1.0, self.renderer.format());
        self.renderer.prepare(&self.device, &self.queue, scene, &uniforms);
        let view = self.target.create_view(&wgpu::TextureViewDescriptor::default());
        let mut encoder = self.device.create_command_encoder(&wgpu::CommandEncoderDescriptor::default());
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("arm view"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                ..Default::default()
            });
            self.renderer.paint(&mut pass);
        }
        self.queue.submit([encoder.finish()])
    }

    /// Waits for everything submitted.
    pub fn wait(&self) -> Result<(), String> {
        self.device
            .poll(wgpu::PollType::Wait {
                submission_index: None,
                timeout: Some(std::time::Duration::from_secs(30)),
            })
            .map(|_| ())
            .map_err(|e| e.to_string())
    }

    /// Renders one frame and reads it back: RGBA bytes, row by row from the top.
    pub fn render(&mut self, scene: &Scene, camera: &Camera) -> Result<Vec<u8>, String> {
        self.submit(scene, camera);
        let [w, h] = self.size;
        let row = padded_row(w);
        let mut encoder = self.device.create_command_encoder(&wgpu::CommandEncoderDescriptor::default());
        encoder.copy_texture_to_buffer(
            self.target.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &self.readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(row),
                    rows_per_image: None,
                },
            },
            wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
        );
        self.queue.submit([encoder.finish()]);
        let (send, receive) = std::sync::mpsc::channel();
        self.readback.slice(..).map_async(wgpu::MapMode::Read, move |r| drop(send.send(r)));
        self.wait()?;
        receive.recv().map_err(|e| e.to_string())?.map_err(|e| e.to_string())?;
        let pixels = {
            let data = self.readback.slice(..).get_mapped_range().map_err(|e| e.to_string())?;
            data.chunks_exact(row as usize).flat_map(|r| &r[..4 * w as usize]).copied().collect()
        };
        self.readback.unmap();
        Ok(pixels)
    }
}
