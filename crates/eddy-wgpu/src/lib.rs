//! Eddy's GPU backend on wgpu — for any GPU vendor (Vulkan, Metal, DX12,
//! GL). This first part holds the device context and the data-parallel
//! primitives every neighbour structure on the GPU is built from: an
//! exclusive prefix sum and a counting sort by cell that gives exactly the
//! CPU's stable order. The WGSL lives in the workspace's `shaders/`, one
//! file per pass, loaded by name ([`shader`]) and validated with naga by
//! `build.rs`, so a shader error fails `cargo build`.
//!
//! The SPH step itself on the GPU (the `Backend` of `eddy-solvers`) is not
//! written yet.
//!
//! # Example
//!
//! ```no_run
//! use eddy_wgpu::{GpuContext, exclusive_scan};
//!
//! let gpu = GpuContext::new()?; // honours WGPU_BACKEND and WGPU_ADAPTER_NAME
//! println!("running on {}", gpu.adapter_name());
//! let (scanned, total) = exclusive_scan(&gpu, &[3, 1, 4, 1, 5])?;
//! assert_eq!(scanned, [0, 3, 4, 8, 9]);
//! assert_eq!(total, 14);
//! # Ok::<(), eddy_wgpu::GpuError>(())
//! ```

/// `(name, source)` of `shaders/<name>.wgsl`, embedded at compile time.
macro_rules! shader_file {
    ($name:literal) => {
        (
            $name,
            include_str!(concat!("../../../shaders/", $name, ".wgsl")),
        )
    };
}

mod backend;
pub mod compose;
pub mod conformance;
mod context;
pub mod layout;
mod scan;
mod sort;

pub use backend::GpuBackend;
pub use context::{GpuContext, GpuError, context_or_skip};
pub use scan::exclusive_scan;
pub use sort::counting_sort;

/// Every WGSL file of `shaders/`, by name (the file name without `.wgsl`).
pub const SHADERS: [(&str, &str); 14] = [
    shader_file!("prefix_sum"),
    shader_file!("counting_sort"),
    shader_file!("sph_prelude"),
    shader_file!("neighbours_brute"),
    shader_file!("neighbours_uniform"),
    shader_file!("neighbours_hashed"),
    shader_file!("neighbours_buckets"),
    shader_file!("neighbours_sliced"),
    shader_file!("grid_build"),
    shader_file!("density"),
    shader_file!("forces"),
    shader_file!("boundaries"),
    shader_file!("integration"),
    shader_file!("statistics"),
];

/// The WGSL source of shader `name`, if there is one.
pub fn shader(name: &str) -> Option<&'static str> {
    SHADERS.iter().find(|(n, _)| *n == name).map(|(_, s)| *s)
}

/// Threads per workgroup in every shader.
pub const WORKGROUP: u32 = 256;
