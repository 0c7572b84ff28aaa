//! visualization_msgs (Jazzy's layout, with texture and mesh_file): the markers RViz and
//! Foxglove draw, for the CoM, CoP, support polygon and contact forces (#26).

use crate::ros_message;
use crate::standard::{
    ColorRGBA, CompressedImage, Duration, Header, Point, Pose, Quaternion, Time, Vector3,
};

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

    /// A marker of `type_` (the constants above) to add, in `frame` at `stamp`, at the
    /// frame's origin (identity pose), of namespace `ns` and `id`.
    pub fn new(stamp: &Time, frame: &str, ns: &str, id: i32, type_: i32, color: ColorRGBA) -> Self {
        Self {
            header: Header {
                stamp: stamp.clone(),
                frame_id: frame.to_string(),
            },
            ns: ns.to_string(),
            id,
            type_,
            action: Self::ADD,
            pose: Pose {
                position: Point::default(),
                orientation: Quaternion::identity(),
            },
            color,
            ..Self::default()
        }
    }

    /// Clears every marker of the frame's viewers: put first in an array that replaces
    /// them all, so what is no longer drawn (a contact that let go) does not stay.
    pub fn delete_all(stamp: &Time, frame: &str) -> Self {
        Self {
            action: Self::DELETEALL,
            ..Self::new(stamp, frame, "", 0, Self::SPHERE, ColorRGBA::default())
        }
    }

    /// A sphere of diameter `d` [m] centred at `at`.
    pub fn sphere(
        stamp: &Time,
        frame: &str,
        ns: &str,
        at: Point,
        d: f64,
        color: ColorRGBA,
    ) -> Self {
        let mut m = Self::new(stamp, frame, ns, 0, Self::SPHERE, color);
        m.pose.position = at;
        m.scale = Vector3 { x: d, y: d, z: d };
        m
    }

    /// An arrow from `from_to[0]` to `from_to[1]`, its shaft `d` [m] thick (head twice as
    /// wide, three times as long).
    pub fn arrow(
        stamp: &Time,
        frame: &str,
        ns: &str,
        id: i32,
        from_to: [Point; 2],
        d: f64,
        color: ColorRGBA,
    ) -> Self {
        let mut m = Self::new(stamp, frame, ns, id, Self::ARROW, color);
        m.points = from_to.to_vec();
        m.scale = Vector3 {
            x: d,
            y: 2.0 * d,
            z: 3.0 * d,
        };
        m
    }
}

impl ColorRGBA {
    /// An opaque colour.
    pub fn rgb(r: f32, g: f32, b: f32) -> Self {
        Self { r, g, b, a: 1.0 }
    }
}

ros_message! {
    /// visualization_msgs/MarkerArray.
    pub struct MarkerArray = "visualization_msgs/msg/MarkerArray", "../defs/visualization_msgs/msg/MarkerArray.msg", deps [Marker] {
        pub markers: Vec<Marker>,
    }
}
