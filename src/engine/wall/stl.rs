//! Reading and writing STL (ASCII and binary) through `stl_io`, with the checks a CAD export
//! needs: empty and truncated files, a binary header that starts with `solid`, and
//! non-finite coordinates are reported, never passed on.

use crate::Vec3;
use std::io::Cursor;
use std::path::{Path, PathBuf};

/// Why an STL file cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum StlError {
    #[error("cannot read {path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{path} is empty")]
    Empty { path: PathBuf },
    #[error(
        "{path} is a binary STL whose header declares {declared} triangles, but its {bytes} bytes \
         hold {held}: the file is truncated or not an STL"
    )]
    Truncated {
        path: PathBuf,
        declared: u64,
        held: u64,
        bytes: u64,
    },
    #[error("{path} is not a valid ASCII STL (at triangle {triangle}): {message}")]
    Ascii {
        path: PathBuf,
        triangle: usize,
        message: String,
    },
    #[error("{path} has no triangles")]
    NoTriangles { path: PathBuf },
    #[error("{path}: triangle {triangle} has a non-finite coordinate (NaN or infinity)")]
    NonFinite { path: PathBuf, triangle: usize },
}

fn to_vec3(v: &stl_io::Vertex) -> Vec3 {
    Vec3::new(v.0[0] as f64, v.0[1] as f64, v.0[2] as f64)
}

/// Reads the triangles of an STL file (ASCII or binary), in the file's units.
pub fn read(path: &Path) -> Result<Vec<[Vec3; 3]>, StlError> {
    let bytes = std::fs::read(path).map_err(|source| StlError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse(&bytes, path)
}

/// Parses STL bytes; `path` is only used in messages.
pub fn parse(bytes: &[u8], path: &Path) -> Result<Vec<[Vec3; 3]>, StlError> {
    let path_buf = || path.to_path_buf();
    if bytes.is_empty() {
        return Err(StlError::Empty { path: path_buf() });
    }
    // A binary STL is exactly 84 + 50 n bytes. Some exporters start binary headers with
    // "solid", so the size decides before the ASCII keyword does.
    let declared = (bytes.len() >= 84)
        .then(|| u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as u64);
    let binary = declared.is_some_and(|n| 84 + 50 * n == bytes.len() as u64);
    let ascii = bytes.starts_with(b"solid ") || bytes.starts_with(b"solid\n");
    let triangles: Vec<stl_io::Triangle> = if binary || !ascii {
        let Some(n) = declared.filter(|_| binary) else {
            return Err(StlError::Truncated {
                path: path_buf(),
                declared: declared.unwrap_or(0),
                held: (bytes.len().saturating_sub(84) / 50) as u64,
                bytes: bytes.len() as u64,
            });
        };
        // Decoded here rather than by stl_io, whose ASCII probe a "solid" header would fool;
        // the size check above guarantees every read is in bounds.
        let mut out = Vec::with_capacity(n as usize);
        for k in 0..n as usize {
            let base = 84 + 50 * k;
            let f = |o: usize| {
                let i = base + o;
                f32::from_le_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]])
            };
            out.push(stl_io::Triangle {
                normal: stl_io::Normal::new([f(0), f(4), f(8)]),
                vertices: [
                    stl_io::Vertex::new([f(12), f(16), f(20)]),
                    stl_io::Vertex::new([f(24), f(28), f(32)]),
                    stl_io::Vertex::new([f(36), f(40), f(44)]),
                ],
            });
        }
        out
    } else {
        let mut cursor = Cursor::new(bytes);
        let reader = stl_io::create_stl_reader(&mut cursor).map_err(|e| StlError::Ascii {
            path: path_buf(),
            triangle: 0,
            message: e.to_string(),
        })?;
        let mut out = Vec::new();
        for (k, t) in reader.enumerate() {
            out.push(t.map_err(|e| StlError::Ascii {
                path: path_buf(),
                triangle: k,
                message: e.to_string(),
            })?);
        }
        out
    };
    if triangles.is_empty() {
        return Err(StlError::NoTriangles { path: path_buf() });
    }
    let mut out = Vec::with_capacity(triangles.len());
    for (k, t) in triangles.iter().enumerate() {
        let v = t.vertices.each_ref().map(to_vec3);
        if !v.iter().all(|x| x.is_finite()) {
            return Err(StlError::NonFinite {
                path: path_buf(),
                triangle: k,
            });
        }
        out.push(v);
    }
    Ok(out)
}

/// Writes triangles as a binary STL, with each facet normal from its winding.
pub fn write(path: &Path, triangles: &[[Vec3; 3]]) -> std::io::Result<()> {
    let facets: Vec<stl_io::Triangle> = triangles
        .iter()
        .map(|t| {
            let n = (t[1] - t[0]).cross(t[2] - t[0]).normalize_or_zero();
            let f = |v: Vec3| stl_io::Vertex::new([v.x as f32, v.y as f32, v.z as f32]);
            stl_io::Triangle {
                normal: stl_io::Normal::new([n.x as f32, n.y as f32, n.z as f32]),
                vertices: [f(t[0]), f(t[1]), f(t[2])],
            }
        })
        .collect();
    let mut bytes = Vec::with_capacity(84 + 50 * facets.len());
    stl_io::write_stl(&mut bytes, facets.iter())?;
    crate::base::files::write_atomic(path, &bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    const ASCII: &str = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n";

    #[test]
    fn ascii_and_binary_read_the_same_triangle() {
        let a = parse(ASCII.as_bytes(), Path::new("a.stl")).unwrap();
        assert_eq!(a, vec![[Vec3::ZERO, Vec3::X, Vec3::Y]]);
        let dir = std::env::temp_dir().join(format!("tumble-stl-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("b.stl");
        write(&p, &a).unwrap();
        assert_eq!(read(&p).unwrap(), a);
        // A binary file whose header begins with "solid" is still read as binary.
        let mut bytes = std::fs::read(&p).unwrap();
        bytes[..6].copy_from_slice(b"solid ");
        assert_eq!(parse(&bytes, &p).unwrap(), a);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn broken_files_are_errors() {
        let p = Path::new("x.stl");
        assert!(matches!(parse(b"", p), Err(StlError::Empty { .. })));
        let truncated = &ASCII.as_bytes()[..60];
        assert!(matches!(parse(truncated, p), Err(StlError::Ascii { .. })));
        let mut binary = vec![0u8; 84 + 50];
        binary[80] = 2; // declares two triangles, holds one
        assert!(matches!(
            parse(&binary, p),
            Err(StlError::Truncated {
                declared: 2,
                held: 1,
                ..
            })
        ));
        binary[80] = 1;
        binary[84 + 12..84 + 16].copy_from_slice(&f32::NAN.to_le_bytes());
        assert!(matches!(
            parse(&binary, p),
            Err(StlError::NonFinite { triangle: 0, .. })
        ));
        assert!(matches!(
            parse(b"solid x\nendsolid x\n", p),
            Err(StlError::NoTriangles { .. })
        ));
    }
}
