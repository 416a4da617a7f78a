//! Every WGSL kernel, for the naga check below (which needs no GPU).

/// (file name, source) of every shader in `shaders/`.
pub const ALL: &[(&str, &str)] = &[
    ("match_error.wgsl", include_str!("../../shaders/match_error.wgsl")),
    ("rasterize.wgsl", include_str!("../../shaders/rasterize.wgsl")),
    ("render.wgsl", include_str!("../../shaders/render.wgsl")),
];

#[cfg(test)]
mod tests {
    use super::ALL;

    /// Parses and validates each shader, then again with its overridable constants resolved for
    /// every tile side the kernels are built for, as wgpu does when it creates a pipeline.
    #[test]
    fn every_shader_parses_and_validates() {
        for (name, source) in ALL {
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
}
