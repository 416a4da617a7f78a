//! The registry of WGSL kernels. Each dispatch file of this module (`match_error.rs`,
//! `rasterize.rs`, `render.rs`) declares its [`Kernel`]: the shader in `shaders/`, the Rust mirror
//! of its uniform struct and the constants both sides rely on. The trait a kernel implements and
//! its CPU twin live in the domain module ([`Scorer`](crate::matching::Scorer) and
//! [`CpuScorer`](crate::matching::CpuScorer), [`Coverage`](crate::tile::Coverage) and
//! [`CpuCoverage`](crate::tile::CpuCoverage), [`StripSource`](crate::export::StripSource) and
//! [`CpuStrips`](crate::export::CpuStrips)); only the GPU implementation is here. The naga test
//! below holds every shader to its mirror, without a GPU.

#[cfg(test)]
use super::{bandwidth, match_error, rasterize, render};

/// A WGSL kernel and what the Rust side assumes of it.
pub struct Kernel {
    /// The file in `shaders/`.
    pub file: &'static str,
    pub source: &'static str,
    /// The uniform struct and its Rust mirror (for the check below).
    #[cfg(test)]
    pub params: Layout,
    /// Constants of the shader and the values the Rust side uses (for the check below).
    #[cfg(test)]
    pub constants: &'static [(&'static str, u32)],
}

impl Kernel {
    /// The compute pipeline of `entry` with the shader's overridable constants set to `overrides`.
    pub fn pipeline(
        &self,
        gpu: &super::GpuContext,
        entry: &'static str,
        overrides: &[(&'static str, u32)],
    ) -> Result<wgpu::ComputePipeline, super::GpuError> {
        gpu.pipeline(self.file, self.source, entry, overrides)
    }
}

/// The layout of a Rust `#[repr(C)]` struct that mirrors a WGSL struct: the WGSL name, the
/// members in order with their byte offsets, and the size.
#[cfg(test)]
pub struct Layout {
    pub wgsl: &'static str,
    pub members: &'static [(&'static str, usize)],
    pub size: usize,
}

/// The `Layout` of Rust struct `$ty` mirroring WGSL struct `$wgsl`, members in order.
#[cfg(test)]
macro_rules! layout {
    ($wgsl:literal, $ty:ty { $($field:ident),* $(,)? }) => {
        $crate::gpu::kernels::Layout {
            wgsl: $wgsl,
            members: &[$((stringify!($field), std::mem::offset_of!($ty, $field))),*],
            size: std::mem::size_of::<$ty>(),
        }
    };
}
#[cfg(test)]
pub(super) use layout;

/// Every kernel.
#[cfg(test)]
pub const ALL: [&Kernel; 4] = [&match_error::KERNEL, &rasterize::KERNEL, &render::KERNEL, &bandwidth::KERNEL];

#[cfg(test)]
mod tests {
    use super::ALL;

    /// Parses and validates each shader, then again with its overridable constants resolved for
    /// every tile side the kernels are built for, as wgpu does when it creates a pipeline.
    #[test]
    fn every_shader_parses_and_validates() {
        for kernel in ALL {
            let (name, source) = (kernel.file, kernel.source);
            let module =
                naga::front::wgsl::parse_str(source).unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(source)));
            let flags = naga::valid::ValidationFlags::all();
            let caps = naga::valid::Capabilities::empty();
            let info = naga::valid::Validator::new(flags, caps)
                .validate(&module)
                .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(source)));
            let overrides = module.overrides.iter().any(|(_, o)| o.name.as_deref() == Some("K"));
            for k in if overrides { 1..=8 } else { 1..=1 } {
                let constants =
                    if overrides { [("K".to_string(), k as f64)].into_iter().collect() } else { Default::default() };
                naga::back::pipeline_constants::process_overrides(&module, &info, None, &constants)
                    .unwrap_or_else(|e| panic!("{name}, K = {k}: {e}"));
            }
        }
    }

    /// Each uniform struct has the members, offsets and size of its Rust mirror, as naga lays it
    /// out, and each shared constant the Rust side's value.
    #[test]
    fn every_uniform_struct_and_shared_constant_matches_the_rust_side() {
        for kernel in ALL {
            let module = naga::front::wgsl::parse_str(kernel.source).expect("parses (the test above)");
            let want = &kernel.params;
            let (members, span) = module
                .types
                .iter()
                .find_map(|(_, ty)| match &ty.inner {
                    naga::TypeInner::Struct { members, span } if ty.name.as_deref() == Some(want.wgsl) => {
                        Some((members, *span))
                    }
                    _ => None,
                })
                .unwrap_or_else(|| panic!("{}: no struct {}", kernel.file, want.wgsl));
            let wgsl: Vec<(&str, usize)> =
                members.iter().map(|m| (m.name.as_deref().unwrap_or("?"), m.offset as usize)).collect();
            assert_eq!(wgsl, want.members, "{}: struct {} against its Rust mirror", kernel.file, want.wgsl);
            assert_eq!(span as usize, want.size, "{}: struct {} size", kernel.file, want.wgsl);
            for &(name, value) in kernel.constants {
                let init = module
                    .constants
                    .iter()
                    .find(|(_, c)| c.name.as_deref() == Some(name))
                    .map(|(_, c)| &module.global_expressions[c.init])
                    .unwrap_or_else(|| panic!("{}: no constant {name}", kernel.file));
                let wgsl = match init {
                    naga::Expression::Literal(naga::Literal::U32(v)) => *v as u64,
                    naga::Expression::Literal(naga::Literal::AbstractInt(v)) => *v as u64,
                    other => panic!("{}: constant {name} is {other:?}, not a u32 literal", kernel.file),
                };
                assert_eq!(wgsl, value as u64, "{}: constant {name}", kernel.file);
            }
        }
    }
}
