//! What can go wrong on a GPU device, typed so that a host can tell a missing adapter from a
//! device that ran out of memory or a request that does not fit its limits.

/// A failure of the GPU path; each displays as one line naming the adapter.
#[derive(Clone, Debug, thiserror::Error)]
pub enum GpuError {
    /// No Vulkan, Metal or DX12 adapter on this machine.
    #[error("no Vulkan (or Metal/DX12) adapter found; for lavapipe: apt-get install -y mesa-vulkan-drivers libvulkan1")]
    NoAdapter,
    /// The adapter would not open a device.
    #[error("{adapter}: cannot open the device: {why}")]
    Device { adapter: String, why: String },
    /// A kernel, pipeline or buffer the device rejected.
    #[error("{adapter}: {why}")]
    Validation { adapter: String, why: String },
    /// The device ran out of memory.
    #[error("{adapter}: out of GPU memory: {why}")]
    OutOfMemory { adapter: String, why: String },
    /// A result could not be read back.
    #[error("{adapter}: reading back a result failed: {why}")]
    Readback { adapter: String, why: String },
    /// A request larger than the device's limits allow (a binding, a dispatch).
    #[error("{adapter}: {what} exceed the device's limits")]
    Limit { adapter: String, what: String },
}
