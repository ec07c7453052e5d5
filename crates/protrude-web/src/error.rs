//! What can go wrong exporting or serving the page.

use std::path::PathBuf;

/// An export or serve that failed; each says what to do about it in one line.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum WebError {
    /// The output folder exists and `force` was not given.
    #[error("the output folder {0} already exists (pass --force to replace it)")]
    OutputExists(PathBuf),
    /// The port asked for is taken by another program.
    #[error("port {0} on 127.0.0.1 is in use (pick another with --port)")]
    PortInUse(u16),
    /// The folder to serve holds no exported page.
    #[error("{0} holds no exported page (no index.html); run `protrude web --scene NAME --out DIR` first")]
    NotASite(PathBuf),
    /// Reading or writing a file failed.
    #[error("{doing} {path}: {source}")]
    Io {
        /// What was being done ("writing", "reading", ...).
        doing: &'static str,
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// Encoding a PNG failed.
    #[error("writing {path}: {message}")]
    Image {
        /// The file.
        path: PathBuf,
        /// The encoder's message.
        message: String,
    },
    /// A link to serve over that cannot be (`--link-mbps`, `--link-latency-ms`).
    #[error("--link-mbps/--link-latency-ms: {0}")]
    Link(String),
    /// The shaders' declarations could not be read back (a WGSL file that does not
    /// parse, a type the page cannot pack).
    #[error("reading the shader layout: {0}")]
    Layout(String),
    /// The renderer refused the scene or the device.
    #[error(transparent)]
    Gpu(#[from] protrude_gpu::GpuError),
    /// The scene or camera was invalid.
    #[error(transparent)]
    Scene(#[from] protrude::Error),
    /// A shader file could not be assembled.
    #[error(transparent)]
    Shader(#[from] protrude_gpu::shaders::ShaderSourceError),
}
