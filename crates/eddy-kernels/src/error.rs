use std::fmt;

/// Why a kernel could not be built.
///
/// Hand-written rather than derived with `thiserror` so that this crate
/// depends on `glam` and nothing else.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum KernelError {
    /// The support radius was zero, negative, NaN or infinite.
    InvalidSupport {
        /// The rejected support radius.
        h: f32,
    },
    /// The support radius is so small or so large that the kernel's
    /// normalisation constants are not finite, non-zero `f32` numbers.
    SupportOutOfRange {
        /// The rejected support radius.
        h: f32,
        /// Which kernel.
        kernel: &'static str,
    },
}

impl fmt::Display for KernelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            KernelError::InvalidSupport { h } => write!(
                f,
                "invalid kernel support radius h = {h}: it must be a finite number greater than zero"
            ),
            KernelError::SupportOutOfRange { h, kernel } => write!(
                f,
                "support radius h = {h:e} is out of the range the {kernel} kernel can represent in f32 \
                 (its normalisation constants overflow or underflow); rescale the problem's units"
            ),
        }
    }
}

impl std::error::Error for KernelError {}
