//! A render target the renderer owns: an MSAA colour texture, its
//! single-sample resolve texture and a depth texture. The offscreen path
//! reads the resolve texture back; a UI may instead show it as a texture
//! (egui: `egui_wgpu::Renderer::register_native_texture` with
//! [`ViewportTarget::resolved_view`]).

use super::renderer::{Renderer, TargetFormat, DEPTH_FORMAT};

/// Textures of one size for one [`TargetFormat`].
#[derive(Debug)]
pub struct ViewportTarget {
    format: TargetFormat,
    size: [u32; 2],
    msaa_view: Option<wgpu::TextureView>,
    resolved: wgpu::Texture,
    resolved_view: wgpu::TextureView,
    depth_view: wgpu::TextureView,
}

impl ViewportTarget {
    /// Textures of `size` px (each side ≥ 1) for this format; a `depth`
    /// of `None` in the format still gets [`DEPTH_FORMAT`] here, so build
    /// the renderer with the target's [`ViewportTarget::format`].
    pub fn new(device: &wgpu::Device, format: TargetFormat, size: [u32; 2]) -> ViewportTarget {
        let format = TargetFormat {
            depth: Some(format.depth.unwrap_or(DEPTH_FORMAT)),
            ..format
        };
        let extent = wgpu::Extent3d {
            width: size[0].max(1),
            height: size[1].max(1),
            depth_or_array_layers: 1,
        };
        let tex =
            |label: &str, fmt: wgpu::TextureFormat, samples: u32, usage: wgpu::TextureUsages| {
                device.create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size: extent,
                    mip_level_count: 1,
                    sample_count: samples,
                    dimension: wgpu::TextureDimension::D2,
                    format: fmt,
                    usage,
                    view_formats: &[],
                })
            };
        let resolved = tex(
            "modescope colour",
            format.color,
            1,
            wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::COPY_SRC
                | wgpu::TextureUsages::TEXTURE_BINDING,
        );
        let msaa_view = (format.sample_count > 1).then(|| {
            tex(
                "modescope colour msaa",
                format.color,
                format.sample_count,
                wgpu::TextureUsages::RENDER_ATTACHMENT,
            )
            .create_view(&Default::default())
        });
        let depth = tex(
            "modescope depth",
            format.depth.unwrap_or(DEPTH_FORMAT),
            format.sample_count,
            wgpu::TextureUsages::RENDER_ATTACHMENT,
        );
        ViewportTarget {
            format,
            size: [extent.width, extent.height],
            msaa_view,
            resolved_view: resolved.create_view(&Default::default()),
            resolved,
            depth_view: depth.create_view(&Default::default()),
        }
    }

    /// The format passes on this target have (build the renderer with it).
    pub fn format(&self) -> TargetFormat {
        self.format
    }

    /// Size, px.
    pub fn size(&self) -> [u32; 2] {
        self.size
    }

    /// The single-sample colour texture that holds the finished picture.
    pub fn resolved(&self) -> &wgpu::Texture {
        &self.resolved
    }

    /// A view of [`ViewportTarget::resolved`], for sampling or showing.
    pub fn resolved_view(&self) -> &wgpu::TextureView {
        &self.resolved_view
    }

    /// Records one pass: clear to the background, then `renderer.paint`.
    /// Call `renderer.prepare` first, with `viewport_px` = this size.
    pub fn render(&self, encoder: &mut wgpu::CommandEncoder, renderer: &Renderer) {
        let (view, resolve_target) = match &self.msaa_view {
            Some(msaa) => (msaa, Some(&self.resolved_view)),
            None => (&self.resolved_view, None),
        };
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("modescope view"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(renderer.clear_color()),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &self.depth_view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        renderer.paint(&mut pass);
    }
}
