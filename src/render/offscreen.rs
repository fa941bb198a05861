//! Pictures with no window or display: render into a texture, read it back
//! into an [`image::RgbaImage`]. The same [`Renderer`] draws a window, an
//! egui viewport and these images.

use image::RgbaImage;

use super::camera::{Camera, ViewPreset};
use super::context::{AdapterPreference, GpuContext};
use super::renderer::{Frame, Layers, Renderer, TargetFormat};
use super::scene::{ConnectionColoring, Motion, Scene};
use super::target::ViewportTarget;
use super::RenderError;
use crate::model::Model;

/// The colour format of offscreen images (sRGB, as PNGs are).
pub const OFFSCREEN_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// How connections are coloured in an offscreen image (owned data).
#[derive(Debug, Clone, PartialEq, Default)]
pub enum Colors {
    /// By role.
    #[default]
    Role,
    /// By a scalar per connection in [0, 1] (strain-energy fraction).
    Scalar(Vec<f64>),
}

/// What to draw and how big.
#[derive(Debug, Clone, PartialEq)]
pub struct OffscreenOptions {
    /// Image width and height, px.
    pub size: [u32; 2],
    /// View direction; the camera is fitted to the model.
    pub view: ViewPreset,
    /// A camera to use instead of the fitted preset.
    pub camera: Option<Camera>,
    /// Phase P in [0, 1): displacement = shape · cos 2πP.
    pub phase: f64,
    /// Largest point displacement as a fraction of the bounding-box diagonal.
    pub amplitude: f64,
    /// Connection colours.
    pub colors: Colors,
    /// What is drawn.
    pub layers: Layers,
    /// Line-width scale (2 for large images).
    pub pixels_per_point: f32,
}

impl Default for OffscreenOptions {
    fn default() -> Self {
        OffscreenOptions {
            size: [800, 600],
            view: ViewPreset::Iso,
            camera: None,
            phase: 0.0,
            amplitude: 0.08,
            colors: Colors::Role,
            layers: Layers::default(),
            pixels_per_point: 1.0,
        }
    }
}

/// A device, a renderer and a target, kept for many pictures.
#[derive(Debug)]
pub struct OffscreenRenderer {
    ctx: GpuContext,
    renderer: Renderer,
    target: Option<ViewportTarget>,
    format: TargetFormat,
}

impl OffscreenRenderer {
    /// On wgpu's preferred adapter.
    pub fn new() -> Result<OffscreenRenderer, RenderError> {
        Self::with_preference(AdapterPreference::Any)
    }

    /// On the adapter this preference picks (tests: [`AdapterPreference::Cpu`]).
    pub fn with_preference(pref: AdapterPreference) -> Result<OffscreenRenderer, RenderError> {
        let ctx = GpuContext::headless_with(pref)?;
        let format = TargetFormat::for_adapter(&ctx.adapter, OFFSCREEN_FORMAT);
        let renderer = Renderer::new(&ctx.device, format);
        Ok(OffscreenRenderer {
            ctx,
            renderer,
            target: None,
            format,
        })
    }

    /// The device in use.
    pub fn context(&self) -> &GpuContext {
        &self.ctx
    }

    /// MSAA sample count in use (4 where supported, else 1).
    pub fn sample_count(&self) -> u32 {
        self.format.sample_count
    }

    /// The camera `render` uses for these options.
    pub fn camera_for(scene: &Scene, options: &OffscreenOptions) -> Camera {
        options.camera.unwrap_or_else(|| {
            let [w, h] = options.size;
            Camera::fitted(
                options.view,
                scene.center(),
                scene.radius(),
                w.max(1) as f32 / h.max(1) as f32,
            )
        })
    }

    /// One picture of the scene, moved by `shape` (six per body) if given.
    pub fn render(
        &mut self,
        scene: &Scene,
        shape: Option<&[f64]>,
        options: &OffscreenOptions,
    ) -> Result<RgbaImage, RenderError> {
        let [w, h] = options.size;
        let max = self.ctx.device.limits().max_texture_dimension_2d;
        if w == 0 || h == 0 || w > max || h > max {
            return Err(RenderError::BadSize {
                width: w,
                height: h,
                max,
            });
        }
        if self.target.as_ref().map(|t| t.size()) != Some([w, h]) {
            self.target = Some(ViewportTarget::new(&self.ctx.device, self.format, [w, h]));
        }
        let camera = Self::camera_for(scene, options);
        let coloring = match &options.colors {
            Colors::Role => ConnectionColoring::Role,
            Colors::Scalar(s) => ConnectionColoring::Scalar(s),
        };
        let frame = Frame {
            motion: shape.map(|shape| Motion {
                shape,
                amplitude: options.amplitude,
                phase: options.phase,
            }),
            coloring,
            layers: options.layers,
            viewport_px: [w, h],
            pixels_per_point: options.pixels_per_point,
        };
        self.renderer
            .prepare(&self.ctx.device, &self.ctx.queue, scene, &camera, &frame)?;
        let Some(target) = self.target.as_ref() else {
            return Err(RenderError::Readback("no target".into()));
        };
        let mut encoder = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("modescope offscreen"),
            });
        target.render(&mut encoder, &self.renderer);
        let row = (w * 4).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT)
            * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let buffer = self.ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("modescope readback"),
            size: row as u64 * h as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: target.resolved(),
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(row),
                    rows_per_image: Some(h),
                },
            },
            wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
        );
        self.ctx.queue.submit([encoder.finish()]);
        let (tx, rx) = std::sync::mpsc::channel();
        buffer.map_async(wgpu::MapMode::Read, .., move |r| {
            let _ = tx.send(r);
        });
        self.ctx
            .device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        match rx.recv() {
            Ok(Ok(())) => {}
            Ok(Err(e)) => return Err(RenderError::Readback(e.to_string())),
            Err(e) => return Err(RenderError::Readback(e.to_string())),
        }
        let mut pixels = Vec::with_capacity((w * h * 4) as usize);
        {
            let view = buffer
                .get_mapped_range(..)
                .map_err(|e| RenderError::Readback(e.to_string()))?;
            for y in 0..h as usize {
                let start = y * row as usize;
                pixels.extend_from_slice(&view[start..start + (w * 4) as usize]);
            }
        }
        buffer.unmap();
        RgbaImage::from_raw(w, h, pixels)
            .ok_or_else(|| RenderError::Readback("image size mismatch".into()))
    }
}

/// One picture of a model, on a fresh device (for many pictures keep an
/// [`OffscreenRenderer`]): `shape` is six entries per body or `None` for the
/// model at rest.
pub fn render_rgba(
    model: &Model,
    shape: Option<&[f64]>,
    options: &OffscreenOptions,
) -> Result<RgbaImage, RenderError> {
    let mut r = OffscreenRenderer::new()?;
    r.render(&Scene::from_model(model), shape, options)
}
