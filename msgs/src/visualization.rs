//! visualization_msgs (Jazzy's layout, with texture and mesh_file): the markers RViz and
//! Foxglove draw, for the CoM, CoP, support polygon and contact forces (#26).

use crate::ros_message;
use crate::standard::{ColorRGBA, CompressedImage, Duration, Header, Point, Pose, Vector3};

ros_message! {
    /// visualization_msgs/UVCoordinate: a texture coordinate.
    pub struct UVCoordinate = "visualization_msgs/msg/UVCoordinate", "../defs/visualization_msgs/msg/UVCoordinate.msg", deps [] {
        pub u: f32,
        pub v: f32,
    }
}

ros_message! {
    /// visualization_msgs/MeshFile: a mesh carried in the message.
    pub struct MeshFile = "visualization_msgs/msg/MeshFile", "../defs/visualization_msgs/msg/MeshFile.msg", deps [] {
        pub filename: String,
        pub data: Vec<u8>,
    }
}

ros_message! {
    /// visualization_msgs/Marker: one shape (`type_`, the constants below) in `header.frame_id`.
    pub struct Marker = "visualization_msgs/msg/Marker", "../defs/visualization_msgs/msg/Marker.msg", deps [Header, Pose, Vector3, ColorRGBA, Duration, Point, CompressedImage, UVCoordinate, MeshFile] {
        pub header: Header,
        pub ns: String,
        pub id: i32,
        #[serde(rename = "type")]
        pub type_: i32,
        pub action: i32,
        pub pose: Pose,
        pub scale: Vector3,
        pub color: ColorRGBA,
        pub lifetime: Duration,
        pub frame_locked: bool,
        pub points: Vec<Point>,
        pub colors: Vec<ColorRGBA>,
        pub texture_resource: String,
        pub texture: CompressedImage,
        pub uv_coordinates: Vec<UVCoordinate>,
        pub text: String,
        pub mesh_resource: String,
        pub mesh_file: MeshFile,
        pub mesh_use_embedded_materials: bool,
    }
}

impl Marker {
    pub const ARROW: i32 = 0;
    pub const CUBE: i32 = 1;
    pub const SPHERE: i32 = 2;
    pub const CYLINDER: i32 = 3;
    pub const LINE_STRIP: i32 = 4;
    pub const LINE_LIST: i32 = 5;
    pub const SPHERE_LIST: i32 = 7;
    pub const TEXT_VIEW_FACING: i32 = 9;
    pub const ADD: i32 = 0;
    pub const DELETE: i32 = 2;
    pub const DELETEALL: i32 = 3;
}

ros_message! {
    /// visualization_msgs/MarkerArray.
    pub struct MarkerArray = "visualization_msgs/msg/MarkerArray", "../defs/visualization_msgs/msg/MarkerArray.msg", deps [Marker] {
        pub markers: Vec<Marker>,
    }
}
