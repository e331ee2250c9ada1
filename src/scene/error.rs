//! What reading or checking a scene can fail with: a file that cannot be read, an
//! OBJ, glTF, texture or scene file that does not parse, a mesh or setting that cannot be
//! drawn.

use std::path::PathBuf;

use super::MeshError;

/// A value a scene, a camera, a light, a material or a shape may not have, said in
/// words: what it is and what it must be (`camera fov must be in (0, 180) degrees,
/// not 190`). What the `check` functions return; the layer above says where it was.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct InvalidValue(pub String);

impl From<String> for InvalidValue {
    fn from(message: String) -> Self {
        InvalidValue(message)
    }
}

impl From<&str> for InvalidValue {
    fn from(message: &str) -> Self {
        InvalidValue(message.to_owned())
    }
}

/// A number as a message shows it: plainly where that is short (`0.5`, `180`), in
/// scientific notation where it is not (`3.4e38`, not 39 digits).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Number(pub f64);

impl Number {
    /// A vector as `[x, y, z]`, each number shown as [`Number`] shows it.
    pub fn vector(v: glam::Vec3) -> String {
        let [x, y, z] = v.to_array().map(Number::from);
        format!("[{x}, {y}, {z}]")
    }
}

impl From<f32> for Number {
    fn from(x: f32) -> Self {
        Number(f64::from(x))
    }
}

impl std::fmt::Display for Number {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let x = self.0;
        let magnitude = x.abs();
        if x.is_finite() && x != 0.0 && !(1e-4..1e7).contains(&magnitude) {
            // Shortest round trip of an f32 where the value is one: `3.4028235e38`.
            let text = if f64::from(x as f32) == x {
                format!("{:e}", x as f32)
            } else {
                format!("{x:e}")
            };
            f.write_str(&text)
        } else if f64::from(x as f32) == x {
            write!(f, "{}", x as f32)
        } else {
            write!(f, "{x}")
        }
    }
}

/// Every error of the scene layer.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// A file could not be read. (The reason is in the message, and not also offered
    /// as a `source`, so that a report of the error chain says it once.)
    #[error("{}: {}", path.display(), crate::text::io_reason(reason))]
    Io {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        reason: std::io::Error,
    },

    /// An OBJ file could not be parsed.
    #[error("{}: not a valid OBJ file: {message}", path.display())]
    Obj {
        /// The file.
        path: PathBuf,
        /// What tobj reported.
        message: String,
    },

    /// An MTL material library could not be parsed, or a material in it is unusable.
    #[error("{}: not a valid MTL file: {message}", path.display())]
    Mtl {
        /// The file.
        path: PathBuf,
        /// What is wrong, with the line.
        message: String,
    },

    /// A glTF file could not be read, or holds something shadelab does not draw.
    #[error("{}: {message}", path.display())]
    Gltf {
        /// The `.gltf` or `.glb` file.
        path: PathBuf,
        /// What is wrong, naming the element (`mesh 2 (`wheel`) primitive 0: ...`).
        message: String,
    },

    /// A mesh is unusable: empty, out-of-range indices, non-finite coordinates.
    #[error("{source_name}: {error}")]
    Mesh {
        /// Where the mesh came from (a file or a shape).
        source_name: String,
        /// What is wrong with it.
        error: MeshError,
    },

    /// A texture could not be read or is unusable.
    #[error("{}: {message}", path.display())]
    Texture {
        /// The image file.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },

    /// A scene file could not be parsed, or names something that does not exist.
    #[error("{}: {message}", path.display())]
    File {
        /// The scene file.
        path: PathBuf,
        /// What is wrong, with the key or line where the parser knows it.
        message: String,
    },

    /// A scene is inconsistent (for example an object refers to a missing material).
    #[error("invalid scene: {0}")]
    Invalid(String),

    /// An image size that cannot be rendered.
    #[error("invalid image size {width}x{height}: {reason}")]
    ImageSize {
        /// Requested width in pixels.
        width: u32,
        /// Requested height in pixels.
        height: u32,
        /// Why it cannot be rendered.
        reason: String,
    },

    /// A mesh asked for by name (`--mesh`) could not be loaded.
    #[error("cannot load mesh `{spec}` (an OBJ or glTF file, or one of the shapes {shapes})")]
    MeshSpec {
        /// What was asked for.
        spec: String,
        /// The shapes there are, for the message.
        shapes: String,
        /// Why it could not be loaded.
        #[source]
        error: Box<SceneError>,
    },

    /// A shape or image that would take more memory than there is.
    #[error(transparent)]
    Memory(#[from] crate::memory::MemoryError),

    /// A setting outside its range, or a spec that does not parse (`--mesh`).
    #[error("{0}")]
    InvalidSetting(String),
}

impl From<InvalidValue> for SceneError {
    fn from(value: InvalidValue) -> Self {
        SceneError::Invalid(value.0)
    }
}

impl SceneError {
    /// An I/O error on `path`.
    pub(crate) fn io(path: impl Into<PathBuf>, reason: std::io::Error) -> Self {
        SceneError::Io {
            path: path.into(),
            reason,
        }
    }
}

/// The scene layer's result type.
pub type Result<T, E = SceneError> = std::result::Result<T, E>;

#[cfg(test)]
mod tests {
    use super::Number;

    #[test]
    fn numbers_are_shown_briefly() {
        let shown = |x: f64| Number(x).to_string();
        assert_eq!(shown(0.5), "0.5");
        assert_eq!(shown(180.0), "180");
        assert_eq!(shown(-0.1), "-0.1");
        assert_eq!(Number::from(0.1f32).to_string(), "0.1");
        assert_eq!(Number::from(f32::MAX).to_string(), "3.4028235e38");
        assert_eq!(shown(1e30), "1e30");
        assert_eq!(shown(1e-9), "1e-9");
        assert_eq!(shown(f64::INFINITY), "inf");
        assert_eq!(shown(1e100), "1e100");
    }
}
