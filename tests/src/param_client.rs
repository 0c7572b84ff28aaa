//! A parameter client over ros2-client's "enhanced" service mapping (what rmw_fastrtps
//! uses): how the tests get and set a running node's parameters, as `ros2 param set` does.

use ros2_client::{Name, ServiceMapping, ServiceTypeName};
use serde::{Deserialize, Serialize};
use std::time::{Duration, Instant};

/// ros2-client wants its own `Message` trait; a newtype serialises as its content.
#[derive(Serialize, Deserialize, Clone, Debug)]
pub struct Msg<T>(pub T);
impl<T: Serialize + for<'de> Deserialize<'de>> ros2_client::Message for Msg<T> {}

/// Calls `<server>/<service>` (type `rcl_interfaces/srv/<srv>`) from `node`, resending
/// the request every 500 ms until a reply comes (30 s at most; then it panics).
pub fn call<Q, P>(
    node: &mut ros2_client::Node,
    server: &str,
    service: &str,
    srv: &str,
    request: Q,
) -> P
where
    Q: Serialize + for<'de> Deserialize<'de> + Clone + 'static,
    P: Serialize + for<'de> Deserialize<'de> + 'static,
{
    let qos = dds_link::qos::parameters();
    let client = node
        .create_client::<Msg<Q>, Msg<P>>(
            ServiceMapping::Enhanced,
            &Name::new(server, service).unwrap(),
            &ServiceTypeName::new("rcl_interfaces", srv),
            qos.clone().into_profile(),
            qos.into_profile(),
        )
        .unwrap();
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs(30) {
        let id = client.send_request(Msg(request.clone())).unwrap();
        let resend = Instant::now();
        while resend.elapsed() < Duration::from_millis(500) {
            if let Ok(Some((rid, Msg(resp)))) = client.receive_response() {
                if rid == id {
                    return resp;
                }
            }
            std::thread::sleep(Duration::from_millis(5));
        }
    }
    panic!("no reply from {server}/{service}");
}

/// Sets the string parameter `name` of node `server` to `value`; whether it was taken,
/// with the node's reason when not.
pub fn set_string(
    node: &mut ros2_client::Node,
    server: &str,
    name: &str,
    value: &str,
) -> (bool, String) {
    use balance_msgs::rcl_interfaces::*;
    let set: SetParametersResponse = call(
        node,
        server,
        "set_parameters",
        "SetParameters",
        SetParametersRequest {
            parameters: vec![Parameter {
                name: name.into(),
                value: ParameterValue {
                    type_: 4,
                    string_value: value.into(),
                    ..Default::default()
                },
            }],
        },
    );
    let r = &set.results[0];
    (r.successful, r.reason.clone())
}
