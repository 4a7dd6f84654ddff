//! The PLY reader: ASCII, binary little and big endian; every scalar type; `vertex` with
//! `x y z` and optional `nx ny nz`; `face` with a `vertex_indices` or `vertex_index` list.
//! Other elements and properties are read past (their sizes are known from the header),
//! never interpreted. The whole file is in memory, so a truncated body is detected by
//! bounds, and no count read from the file sizes an allocation beyond the data's length.

use crate::raw::RawMesh;
use crate::{Location, MeshError};

/// A PLY scalar type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    /// Both the original names and the sized aliases (`int8`, `float32`, ...).
    fn parse(name: &str) -> Option<Scalar> {
        Some(match name {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    fn is_integer(self) -> bool {
        !matches!(self, Scalar::F32 | Scalar::F64)
    }

    fn name(self) -> &'static str {
        match self {
            Scalar::I8 => "char",
            Scalar::U8 => "uchar",
            Scalar::I16 => "short",
            Scalar::U16 => "ushort",
            Scalar::I32 => "int",
            Scalar::U32 => "uint",
            Scalar::F32 => "float",
            Scalar::F64 => "double",
        }
    }
}

#[derive(Debug, Clone, Copy)]
enum Kind {
    Scalar(Scalar),
    List { count: Scalar, item: Scalar },
}

#[derive(Debug, Clone)]
struct Property {
    name: String,
    kind: Kind,
}

#[derive(Debug, Clone)]
struct Element {
    name: String,
    count: usize,
    properties: Vec<Property>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Format {
    Ascii,
    LittleEndian,
    BigEndian,
}

struct Header {
    format: Format,
    elements: Vec<Element>,
    /// Byte offset of the body.
    body: usize,
}

fn header_error(file: &str, line: usize, problem: impl Into<String>) -> MeshError {
    MeshError::Header {
        file: file.to_owned(),
        line,
        problem: problem.into(),
    }
}

fn parse_header(data: &[u8], file: &str) -> Result<Header, MeshError> {
    let mut pos = 0;
    let mut line_no = 0;
    let mut format = None;
    let mut elements: Vec<Element> = Vec::new();
    loop {
        line_no += 1;
        let Some(len) = data
            .get(pos..)
            .and_then(|rest| rest.iter().position(|&b| b == b'\n'))
        else {
            return Err(header_error(
                file,
                line_no,
                "the header has no end_header line",
            ));
        };
        let raw = &data[pos..pos + len];
        pos += len + 1;
        let Ok(text) = std::str::from_utf8(raw) else {
            return Err(header_error(file, line_no, "the header is not text"));
        };
        let text = text.trim_end_matches('\r');
        let words: Vec<&str> = text.split_ascii_whitespace().collect();
        if line_no == 1 {
            if text.trim() != "ply" {
                return Err(header_error(
                    file,
                    1,
                    "not a PLY file: the first line is not \"ply\"",
                ));
            }
            continue;
        }
        match words.as_slice() {
            [] => {}
            ["comment", ..] | ["obj_info", ..] => {}
            ["format", kind, version] => {
                if *version != "1.0" {
                    return Err(header_error(
                        file,
                        line_no,
                        format!("unsupported PLY version {version}"),
                    ));
                }
                format = Some(match *kind {
                    "ascii" => Format::Ascii,
                    "binary_little_endian" => Format::LittleEndian,
                    "binary_big_endian" => Format::BigEndian,
                    other => {
                        return Err(header_error(
                            file,
                            line_no,
                            format!("unknown format {other:?}"),
                        ));
                    }
                });
            }
            ["element", name, count] => {
                let count = count.parse::<usize>().map_err(|_| {
                    header_error(
                        file,
                        line_no,
                        format!("element {name}: bad count {count:?}"),
                    )
                })?;
                elements.push(Element {
                    name: (*name).to_owned(),
                    count,
                    properties: Vec::new(),
                });
            }
            ["property", "list", count, item, name] => {
                let count_type = Scalar::parse(count).ok_or_else(|| {
                    header_error(file, line_no, format!("unknown type {count:?}"))
                })?;
                if !count_type.is_integer() {
                    return Err(header_error(
                        file,
                        line_no,
                        format!(
                            "list {name}: the length type must be an integer type, got {count}"
                        ),
                    ));
                }
                let item = Scalar::parse(item)
                    .ok_or_else(|| header_error(file, line_no, format!("unknown type {item:?}")))?;
                let element = elements
                    .last_mut()
                    .ok_or_else(|| header_error(file, line_no, "a property before any element"))?;
                element.properties.push(Property {
                    name: (*name).to_owned(),
                    kind: Kind::List {
                        count: count_type,
                        item,
                    },
                });
            }
            ["property", ty, name] => {
                let ty = Scalar::parse(ty)
                    .ok_or_else(|| header_error(file, line_no, format!("unknown type {ty:?}")))?;
                let element = elements
                    .last_mut()
                    .ok_or_else(|| header_error(file, line_no, "a property before any element"))?;
                element.properties.push(Property {
                    name: (*name).to_owned(),
                    kind: Kind::Scalar(ty),
                });
            }
            ["end_header"] => break,
            _ => {
                return Err(header_error(file, line_no, format!("cannot read {text:?}")));
            }
        }
    }
    let format = format.ok_or_else(|| header_error(file, line_no, "no format line"))?;
    Ok(Header {
        format,
        elements,
        body: pos,
    })
}

/// Why a value could not be read.
enum ReadError {
    End,
    Bad(String),
}

/// The body, read one value at a time.
enum Body<'a> {
    Ascii(std::str::SplitAsciiWhitespace<'a>),
    Binary {
        data: &'a [u8],
        pos: usize,
        big: bool,
    },
}

impl Body<'_> {
    fn read(&mut self, ty: Scalar) -> Result<f64, ReadError> {
        match self {
            Body::Ascii(tokens) => {
                let token = tokens.next().ok_or(ReadError::End)?;
                if ty.is_integer() {
                    token
                        .parse::<i64>()
                        .map(|v| v as f64)
                        .map_err(|_| ReadError::Bad(token.to_owned()))
                } else {
                    token
                        .parse::<f64>()
                        .map_err(|_| ReadError::Bad(token.to_owned()))
                }
            }
            Body::Binary { data, pos, big } => {
                let size = ty.size();
                let bytes = data.get(*pos..*pos + size).ok_or(ReadError::End)?;
                *pos += size;
                Ok(decode(ty, bytes, *big))
            }
        }
    }

    /// Reads past `n` values of type `ty`.
    fn skip(&mut self, ty: Scalar, n: usize) -> Result<(), ReadError> {
        match self {
            Body::Ascii(tokens) => {
                for _ in 0..n {
                    tokens.next().ok_or(ReadError::End)?;
                }
                Ok(())
            }
            Body::Binary { data, pos, .. } => {
                let end = n
                    .checked_mul(ty.size())
                    .and_then(|bytes| pos.checked_add(bytes))
                    .filter(|&end| end <= data.len())
                    .ok_or(ReadError::End)?;
                *pos = end;
                Ok(())
            }
        }
    }
}

/// Decodes one binary scalar; `bytes` has exactly `ty.size()` bytes.
fn decode(ty: Scalar, bytes: &[u8], big: bool) -> f64 {
    fn arr<const N: usize>(bytes: &[u8]) -> [u8; N] {
        let mut out = [0u8; N];
        out.copy_from_slice(&bytes[..N]);
        out
    }
    macro_rules! num {
        ($t:ty, $n:literal) => {{
            let a = arr::<$n>(bytes);
            (if big {
                <$t>::from_be_bytes(a)
            } else {
                <$t>::from_le_bytes(a)
            }) as f64
        }};
    }
    match ty {
        Scalar::I8 => num!(i8, 1),
        Scalar::U8 => num!(u8, 1),
        Scalar::I16 => num!(i16, 2),
        Scalar::U16 => num!(u16, 2),
        Scalar::I32 => num!(i32, 4),
        Scalar::U32 => num!(u32, 4),
        Scalar::F32 => f64::from(if big {
            f32::from_be_bytes(arr::<4>(bytes))
        } else {
            f32::from_le_bytes(arr::<4>(bytes))
        }),
        Scalar::F64 => num!(f64, 8),
    }
}

/// What a property of the vertex or face element feeds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Role {
    Skip,
    Coordinate(usize),
    Normal(usize),
    FaceIndices,
}

const COORDINATE_NAMES: [&str; 3] = ["x", "y", "z"];
const NORMAL_NAMES: [&str; 3] = ["nx", "ny", "nz"];
/// The face list names in use: `vertex_indices` (the PLY paper, most tools) and
/// `vertex_index` (some exporters).
const FACE_LIST_NAMES: [&str; 2] = ["vertex_indices", "vertex_index"];

/// Assigns roles to the properties of `element`; checks the ones the mesh needs.
fn roles(element: &Element, file: &str) -> Result<Vec<Role>, MeshError> {
    let mut roles = vec![Role::Skip; element.properties.len()];
    let find = |name: &str| element.properties.iter().position(|p| p.name == name);
    let bad = |problem: String| MeshError::Malformed {
        file: file.to_owned(),
        at: Location::element(&element.name, 0),
        problem,
    };
    match element.name.as_str() {
        "vertex" => {
            for (axis, name) in COORDINATE_NAMES.iter().enumerate() {
                let i = find(name)
                    .ok_or_else(|| bad(format!("the vertex element has no {name} property")))?;
                if matches!(element.properties[i].kind, Kind::List { .. }) {
                    return Err(bad(format!(
                        "vertex property {name} is a list, not a number"
                    )));
                }
                roles[i] = Role::Coordinate(axis);
            }
            let normals: Vec<Option<usize>> = NORMAL_NAMES.iter().map(|n| find(n)).collect();
            if let [Some(a), Some(b), Some(c)] = normals[..] {
                for (axis, i) in [a, b, c].into_iter().enumerate() {
                    if matches!(element.properties[i].kind, Kind::Scalar(_)) {
                        roles[i] = Role::Normal(axis);
                    }
                }
            }
        }
        "face" => {
            let i = FACE_LIST_NAMES
                .iter()
                .find_map(|n| find(n))
                .ok_or_else(|| {
                    bad("the face element has no vertex_indices or vertex_index list".into())
                })?;
            match element.properties[i].kind {
                Kind::List { item, .. } if item.is_integer() => roles[i] = Role::FaceIndices,
                Kind::List { item, .. } => {
                    return Err(bad(format!(
                        "face list {} has item type {}, not an integer type",
                        element.properties[i].name,
                        item.name()
                    )));
                }
                Kind::Scalar(_) => {
                    return Err(bad(format!(
                        "face property {} is not a list",
                        element.properties[i].name
                    )));
                }
            }
        }
        _ => {}
    }
    Ok(roles)
}

/// Reads a PLY file held in memory. `file` names the source in errors.
pub(crate) fn read(data: &[u8], file: &str) -> Result<RawMesh, MeshError> {
    let header = parse_header(data, file)?;
    let body_bytes = data.get(header.body..).unwrap_or(&[]);
    let mut body = match header.format {
        Format::Ascii => {
            // Non-UTF-8 bytes in an ASCII body can only be garbage; read the valid prefix
            // and let the missing values show up as a truncation at their element.
            let text = match std::str::from_utf8(body_bytes) {
                Ok(text) => text,
                Err(e) => std::str::from_utf8(&body_bytes[..e.valid_up_to()]).unwrap_or(""),
            };
            Body::Ascii(text.split_ascii_whitespace())
        }
        Format::LittleEndian => Body::Binary {
            data: body_bytes,
            pos: 0,
            big: false,
        },
        Format::BigEndian => Body::Binary {
            data: body_bytes,
            pos: 0,
            big: true,
        },
    };
    let mut raw = RawMesh::default();
    let mut seen_vertex = false;
    let mut seen_face = false;
    let mut face_buffer: Vec<i64> = Vec::new();
    for element in &header.elements {
        let is_vertex = element.name == "vertex";
        let is_face = element.name == "face";
        if (is_vertex && seen_vertex) || (is_face && seen_face) {
            return Err(MeshError::Malformed {
                file: file.to_owned(),
                at: Location::element(&element.name, 0),
                problem: format!("a second {} element", element.name),
            });
        }
        seen_vertex |= is_vertex;
        seen_face |= is_face;
        let roles = roles(element, file)?;
        let has_normals = roles.iter().any(|r| matches!(r, Role::Normal(_)));
        // No count from the file sizes an allocation beyond the body's length.
        let capacity = element.count.min(body_bytes.len());
        if is_vertex {
            raw.vertices.reserve(capacity);
            if has_normals {
                raw.normals = Some(Vec::with_capacity(capacity));
            }
        }
        for index in 0..element.count {
            let at = || Location::element(&element.name, index);
            let fail = |e: ReadError, property: &Property, ty: Scalar| match e {
                ReadError::End => MeshError::Truncated {
                    file: file.to_owned(),
                    at: at(),
                },
                ReadError::Bad(token) => MeshError::BadNumber {
                    file: file.to_owned(),
                    at: at(),
                    field: property.name.clone(),
                    token,
                    expected: ty.name(),
                },
            };
            let mut position = [0.0; 3];
            let mut normal = [0.0; 3];
            face_buffer.clear();
            let mut has_face_list = false;
            for (property, role) in element.properties.iter().zip(&roles) {
                match property.kind {
                    Kind::Scalar(ty) => {
                        let value = body.read(ty).map_err(|e| fail(e, property, ty))?;
                        match *role {
                            Role::Coordinate(axis) => position[axis] = value,
                            Role::Normal(axis) => normal[axis] = value,
                            Role::Skip | Role::FaceIndices => {}
                        }
                    }
                    Kind::List { count, item } => {
                        let n = body.read(count).map_err(|e| fail(e, property, count))?;
                        if n < 0.0 {
                            return Err(MeshError::Malformed {
                                file: file.to_owned(),
                                at: at(),
                                problem: format!("list {} has negative length {n}", property.name),
                            });
                        }
                        let n = n as usize;
                        if *role == Role::FaceIndices && !has_face_list {
                            has_face_list = true;
                            for _ in 0..n {
                                let v = body.read(item).map_err(|e| fail(e, property, item))?;
                                face_buffer.push(v as i64);
                            }
                        } else {
                            body.skip(item, n).map_err(|e| fail(e, property, item))?;
                        }
                    }
                }
            }
            if is_vertex {
                for (axis, value) in position.iter().enumerate() {
                    check_finite(*value, COORDINATE_NAMES[axis], file, at)?;
                }
                raw.vertices.push(position);
                if let Some(normals) = raw.normals.as_mut() {
                    for (axis, value) in normal.iter().enumerate() {
                        check_finite(*value, NORMAL_NAMES[axis], file, at)?;
                    }
                    normals.push(normal);
                }
            } else if is_face {
                raw.push_face(&face_buffer, at(), 0);
            }
        }
    }
    Ok(raw)
}

fn check_finite(
    value: f64,
    field: &'static str,
    file: &str,
    at: impl Fn() -> Location,
) -> Result<(), MeshError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(MeshError::NonFinite {
            file: file.to_owned(),
            at: at(),
            field,
            value,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decodes_both_byte_orders() {
        assert_eq!(decode(Scalar::I16, &[0xff, 0xfe], false), -257.0);
        assert_eq!(decode(Scalar::I16, &[0xff, 0xfe], true), -2.0);
        assert_eq!(decode(Scalar::F32, &1.5f32.to_be_bytes(), true), 1.5);
        assert_eq!(decode(Scalar::F64, &(-0.25f64).to_le_bytes(), false), -0.25);
        assert_eq!(decode(Scalar::U32, &[1, 0, 0, 0], false), 1.0);
    }

    #[test]
    fn header_needs_ply_magic_and_end() {
        assert!(matches!(
            parse_header(b"plx\nend_header\n", "f"),
            Err(MeshError::Header { line: 1, .. })
        ));
        assert!(matches!(
            parse_header(b"ply\nformat ascii 1.0\n", "f"),
            Err(MeshError::Header { .. })
        ));
        let header = parse_header(b"ply\r\nformat ascii 1.0\r\nend_header\r\n1 2", "f").unwrap();
        assert_eq!(header.format, Format::Ascii);
        assert_eq!(header.body, 35);
    }
}
