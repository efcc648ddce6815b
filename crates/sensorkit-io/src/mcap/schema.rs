//! The protobuf schemas of the Foxglove messages, as serialized `FileDescriptorSet`s.
//!
//! An MCAP channel with `protobuf` encoding carries its schema as a `google.protobuf.FileDescriptorSet`
//! holding the message's `.proto` file and every file it imports (Foxglove Studio and the
//! `mcap-protobuf-support` decoder build their message classes from it). Instead of running
//! `protoc` on the `.proto` text at build time, the descriptors are built here with `prost-types`
//! from a table that transcribes the published `foxglove/*.proto` files field by field (name,
//! number, type, repeated), one file per message as Foxglove lays them out (`foxglove/LaserScan.proto`,
//! …, `google/protobuf/timestamp.proto`). The structs of [`super::proto`] encode a subset of
//! the same fields; the round trip through a protobuf reader is tested by
//! `crates/sensorkit-cli/tests/mcap_export_cli.rs`.

use prost::Message as _;
use prost_types::field_descriptor_proto::{Label, Type};
use prost_types::{
    DescriptorProto, EnumDescriptorProto, EnumValueDescriptorProto, FieldDescriptorProto, FileDescriptorProto,
    FileDescriptorSet,
};

/// A field's type: a scalar, or a message / enum by full name.
#[derive(Clone, Copy)]
enum Ty {
    Double,
    Int64,
    Int32,
    Fixed32,
    Bool,
    Str,
    Bytes,
    Msg(&'static str),
    Enum(&'static str),
}

/// One field: name, number, type, repeated.
type F = (&'static str, i32, Ty, bool);

/// One message: full name, fields, and its nested enums (name, values).
struct Def {
    name: &'static str,
    fields: &'static [F],
    enums: &'static [(&'static str, &'static [(&'static str, i32)])],
}

use Ty::*;

const TS: Ty = Msg("google.protobuf.Timestamp");
const POSE: Ty = Msg("foxglove.Pose");
const COLOR: Ty = Msg("foxglove.Color");
const V3: Ty = Msg("foxglove.Vector3");
const P3: Ty = Msg("foxglove.Point3");

const XYZ: &[F] = &[("x", 1, Double, false), ("y", 2, Double, false), ("z", 3, Double, false)];

/// The messages, transcribed from the published `.proto` files.
const DEFS: &[Def] = &[
    Def {
        name: "google.protobuf.Timestamp",
        fields: &[("seconds", 1, Int64, false), ("nanos", 2, Int32, false)],
        enums: &[],
    },
    Def {
        name: "google.protobuf.Duration",
        fields: &[("seconds", 1, Int64, false), ("nanos", 2, Int32, false)],
        enums: &[],
    },
    Def { name: "foxglove.Vector3", fields: XYZ, enums: &[] },
    Def { name: "foxglove.Point3", fields: XYZ, enums: &[] },
    Def {
        name: "foxglove.Quaternion",
        fields: &[("x", 1, Double, false), ("y", 2, Double, false), ("z", 3, Double, false), ("w", 4, Double, false)],
        enums: &[],
    },
    Def {
        name: "foxglove.Pose",
        fields: &[("position", 1, V3, false), ("orientation", 2, Msg("foxglove.Quaternion"), false)],
        enums: &[],
    },
    Def {
        name: "foxglove.Color",
        fields: &[("r", 1, Double, false), ("g", 2, Double, false), ("b", 3, Double, false), ("a", 4, Double, false)],
        enums: &[],
    },
    Def { name: "foxglove.KeyValuePair", fields: &[("key", 1, Str, false), ("value", 2, Str, false)], enums: &[] },
    Def {
        name: "foxglove.LaserScan",
        fields: &[
            ("timestamp", 1, TS, false),
            ("frame_id", 2, Str, false),
            ("pose", 3, POSE, false),
            ("start_angle", 4, Double, false),
            ("end_angle", 5, Double, false),
            ("ranges", 6, Double, true),
            ("intensities", 7, Double, true),
        ],
        enums: &[],
    },
    Def {
        name: "foxglove.FrameTransform",
        fields: &[
            ("timestamp", 1, TS, false),
            ("parent_frame_id", 2, Str, false),
            ("child_frame_id", 3, Str, false),
            ("translation", 4, V3, false),
            ("rotation", 5, Msg("foxglove.Quaternion"), false),
        ],
        enums: &[],
    },
    Def {
        name: "foxglove.PosesInFrame",
        fields: &[("timestamp", 1, TS, false), ("frame_id", 2, Str, false), ("poses", 3, POSE, true)],
        enums: &[],
    },
    Def {
        name: "foxglove.ArrowPrimitive",
        fields: &[
            ("pose", 1, POSE, false),
            ("shaft_length", 2, Double, false),
            ("shaft_diameter", 3, Double, false),
            ("head_length", 4, Double, false),
            ("head_diameter", 5, Double, false),
            ("color", 6, COLOR, false),
        ],
        enums: &[],
    },
    Def {
        name: "foxglove.CubePrimitive",
        fields: &[("pose", 1, POSE, false), ("size", 2, V3, false), ("color", 3, COLOR, false)],
        enums: &[],
    },
    Def {
        name: "foxglove.SpherePrimitive",
        fields: &[("pose", 1, POSE, false), ("size", 2, V3, false), ("color", 3, COLOR, false)],
        enums: &[],
    },
    Def {
        name: "foxglove.CylinderPrimitive",
        fields: &[
            ("pose", 1, POSE, false),
            ("size", 2, V3, false),
            ("bottom_scale", 3, Double, false),
            ("top_scale", 4, Double, false),
            ("color", 5, COLOR, false),
        ],
        enums: &[],
    },
    Def {
        name: "foxglove.LinePrimitive",
        fields: &[
            ("type", 1, Enum("foxglove.LinePrimitive.Type"), false),
            ("pose", 2, POSE, false),
            ("thickness", 3, Double, false),
            ("scale_invariant", 4, Bool, false),
            ("points", 5, P3, true),
            ("color", 6, COLOR, false),
            ("colors", 7, COLOR, true),
            ("indices", 8, Fixed32, true),
        ],
        enums: &[("Type", &[("LINE_STRIP", 0), ("LINE_LOOP", 1), ("LINE_LIST", 2)])],
    },
    Def {
        name: "foxglove.TriangleListPrimitive",
        fields: &[
            ("pose", 1, POSE, false),
            ("points", 2, P3, true),
            ("color", 3, COLOR, false),
            ("colors", 4, COLOR, true),
            ("indices", 5, Fixed32, true),
        ],
        enums: &[],
    },
    Def {
        name: "foxglove.TextPrimitive",
        fields: &[
            ("pose", 1, POSE, false),
            ("billboard", 2, Bool, false),
            ("font_size", 3, Double, false),
            ("scale_invariant", 4, Bool, false),
            ("color", 5, COLOR, false),
            ("text", 6, Str, false),
        ],
        enums: &[],
    },
    Def {
        name: "foxglove.ModelPrimitive",
        fields: &[
            ("pose", 1, POSE, false),
            ("scale", 2, V3, false),
            ("color", 3, COLOR, false),
            ("override_color", 4, Bool, false),
            ("url", 5, Str, false),
            ("media_type", 6, Str, false),
            ("data", 7, Bytes, false),
        ],
        enums: &[],
    },
    Def {
        name: "foxglove.SceneEntity",
        fields: &[
            ("timestamp", 1, TS, false),
            ("frame_id", 2, Str, false),
            ("id", 3, Str, false),
            ("lifetime", 4, Msg("google.protobuf.Duration"), false),
            ("frame_locked", 5, Bool, false),
            ("metadata", 6, Msg("foxglove.KeyValuePair"), true),
            ("arrows", 7, Msg("foxglove.ArrowPrimitive"), true),
            ("cubes", 8, Msg("foxglove.CubePrimitive"), true),
            ("spheres", 9, Msg("foxglove.SpherePrimitive"), true),
            ("cylinders", 10, Msg("foxglove.CylinderPrimitive"), true),
            ("lines", 11, Msg("foxglove.LinePrimitive"), true),
            ("triangles", 12, Msg("foxglove.TriangleListPrimitive"), true),
            ("texts", 13, Msg("foxglove.TextPrimitive"), true),
            ("models", 14, Msg("foxglove.ModelPrimitive"), true),
        ],
        enums: &[],
    },
    Def {
        name: "foxglove.SceneEntityDeletion",
        fields: &[
            ("timestamp", 1, TS, false),
            ("type", 2, Enum("foxglove.SceneEntityDeletion.Type"), false),
            ("id", 3, Str, false),
        ],
        enums: &[("Type", &[("MATCHING_ID", 0), ("ALL", 1)])],
    },
    Def {
        name: "foxglove.SceneUpdate",
        fields: &[
            ("deletions", 1, Msg("foxglove.SceneEntityDeletion"), true),
            ("entities", 2, Msg("foxglove.SceneEntity"), true),
        ],
        enums: &[],
    },
];

fn def(name: &str) -> Option<&'static Def> {
    DEFS.iter().find(|d| d.name == name)
}

/// `foxglove.LaserScan` → `foxglove/LaserScan.proto`; `google.protobuf.Timestamp` →
/// `google/protobuf/timestamp.proto`.
fn file_name(message: &str) -> String {
    match message.rsplit_once('.') {
        Some(("google.protobuf", m)) => format!("google/protobuf/{}.proto", m.to_lowercase()),
        Some((package, m)) => format!("{}/{m}.proto", package.replace('.', "/")),
        None => format!("{message}.proto"),
    }
}

fn field(f: &F) -> FieldDescriptorProto {
    let (name, number, ty, repeated) = *f;
    let (t, type_name) = match ty {
        Double => (Type::Double, None),
        Int64 => (Type::Int64, None),
        Int32 => (Type::Int32, None),
        Fixed32 => (Type::Fixed32, None),
        Bool => (Type::Bool, None),
        Str => (Type::String, None),
        Bytes => (Type::Bytes, None),
        Msg(m) => (Type::Message, Some(format!(".{m}"))),
        Enum(e) => (Type::Enum, Some(format!(".{e}"))),
    };
    FieldDescriptorProto {
        name: Some(name.to_string()),
        number: Some(number),
        label: Some(if repeated { Label::Repeated } else { Label::Optional } as i32),
        r#type: Some(t as i32),
        type_name,
        json_name: None,
        ..Default::default()
    }
}

fn file(d: &Def) -> FileDescriptorProto {
    let (package, short) = d.name.rsplit_once('.').unwrap_or(("", d.name));
    let mut dependency: Vec<String> = d
        .fields
        .iter()
        .filter_map(|f| match f.2 {
            Msg(m) => Some(file_name(m)),
            _ => None,
        })
        .collect();
    dependency.sort();
    dependency.dedup();
    let enum_type = d
        .enums
        .iter()
        .map(|(name, values)| EnumDescriptorProto {
            name: Some(name.to_string()),
            value: values
                .iter()
                .map(|(n, v)| EnumValueDescriptorProto { name: Some(n.to_string()), number: Some(*v), options: None })
                .collect(),
            ..Default::default()
        })
        .collect();
    FileDescriptorProto {
        name: Some(file_name(d.name)),
        package: Some(package.to_string()),
        dependency,
        message_type: vec![DescriptorProto {
            name: Some(short.to_string()),
            field: d.fields.iter().map(field).collect(),
            enum_type,
            ..Default::default()
        }],
        syntax: Some("proto3".to_string()),
        ..Default::default()
    }
}

/// Appends `name`'s file after the files it imports (depth first, each once).
fn closure(name: &str, out: &mut Vec<&'static str>) {
    let Some(d) = def(name) else { return };
    if out.contains(&d.name) {
        return;
    }
    for f in d.fields {
        if let Msg(m) = f.2 {
            closure(m, out);
        }
    }
    out.push(d.name);
}

/// The serialized `FileDescriptorSet` of message `name` (e.g. `"foxglove.LaserScan"`): its file
/// and every file it imports, imports first. `None` for a message sensorkit does not know.
pub fn descriptor_set(name: &str) -> Option<Vec<u8>> {
    def(name)?;
    let mut names = Vec::new();
    closure(name, &mut names);
    let set = FileDescriptorSet { file: names.iter().filter_map(|n| def(n)).map(file).collect() };
    Some(set.encode_to_vec())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_laser_scan_schema_holds_its_file_and_its_imports_first() {
        let bytes = descriptor_set("foxglove.LaserScan").unwrap();
        let set = FileDescriptorSet::decode(bytes.as_slice()).unwrap();
        let names: Vec<&str> = set.file.iter().filter_map(|f| f.name.as_deref()).collect();
        assert_eq!(names.last(), Some(&"foxglove/LaserScan.proto"));
        for dep in ["google/protobuf/timestamp.proto", "foxglove/Pose.proto", "foxglove/Vector3.proto"] {
            assert!(names.contains(&dep), "{names:?}");
        }
        // Every import is in the set, and comes before the file that imports it.
        for (i, f) in set.file.iter().enumerate() {
            for d in &f.dependency {
                let j = names.iter().position(|n| n == d).unwrap();
                assert!(j < i, "{d} after {:?}", f.name);
            }
        }
        let scan = &set.file.last().unwrap().message_type[0];
        let ranges = scan.field.iter().find(|f| f.name.as_deref() == Some("ranges")).unwrap();
        assert_eq!((ranges.number, ranges.label), (Some(6), Some(Label::Repeated as i32)));
    }

    #[test]
    fn every_referenced_type_is_declared_and_unknown_names_have_no_schema() {
        for d in DEFS {
            for f in d.fields {
                if let Msg(m) = f.2 {
                    assert!(def(m).is_some(), "{} refers to undeclared {m}", d.name);
                }
                if let Enum(e) = f.2 {
                    let (owner, short) = e.rsplit_once('.').unwrap();
                    assert!(def(owner).unwrap().enums.iter().any(|(n, _)| *n == short), "{e}");
                }
            }
        }
        assert!(descriptor_set("foxglove.SceneUpdate").is_some());
        assert!(descriptor_set("foxglove.Nothing").is_none());
        assert_eq!(file_name("google.protobuf.Duration"), "google/protobuf/duration.proto");
    }
}
