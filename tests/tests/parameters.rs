//! Parameters at run time: the controller's six parameter services answer a client that
//! is not ros2-client (Python `cyclonedds`, rmw_cyclonedds' request header, types from the
//! .srv files), a set validates like the file loader, `/parameter_events` reports it, and
//! a new K_f takes effect on the next cycle without a jump in the torque.

use integration_tests::{peer_result, python_peer, Graph};
use serde_json::Value;

#[test]
fn cyclone_client_gets_sets_lists_and_describes_and_kf_changes_bumplessly() {
    let g = Graph::start(
        "config/ito2017_table1.yaml",
        &[
            "sim_robot:mode:=realtime",
            "balance_controller:mode:=realtime",
            "sim_robot:duration:=12.0",
        ],
    );
    let client = python_peer(
        "ros_params.py",
        &[
            "session",
            &g.domain.to_string(),
            "40",
            "/balance_controller",
        ],
    );
    let (mut sim, _csv) = g.spawn_sim();
    let v = peer_result(client);
    let _ = sim.kill();
    let _ = sim.wait();

    let names: Vec<&str> = v["list"]["names"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_str().unwrap())
        .collect();
    for n in [
        "kf",
        "kd",
        "mode",
        "model.body_mass",
        "watchdog.deadline",
        "use_sim_time",
    ] {
        assert!(names.contains(&n), "list_parameters lacks {n}: {names:?}");
    }
    for pfx in ["model", "watchdog", "safe"] {
        assert!(
            v["list"]["prefixes"]
                .as_array()
                .unwrap()
                .contains(&Value::from(pfx)),
            "{v}"
        );
    }
    let kf = &v["describe"][0];
    assert_eq!(
        (kf["name"].as_str(), kf["type"].as_u64()),
        (Some("kf"), Some(3))
    );
    assert_eq!(kf["read_only"], false);
    assert_eq!(kf["float_range"][0], serde_json::json!([0.0, 1e5, 0.0]));
    assert!(
        kf["description"]
            .as_str()
            .unwrap()
            .contains("Integral gain"),
        "{kf}"
    );
    assert_eq!(
        v["describe"][1]["read_only"], true,
        "mode is fixed once running"
    );
    // The values the parameter file loaded (Table 1), types as ParameterType numbers.
    assert_eq!(v["get"], serde_json::json!([[3, 0.075], [3, 1.25]]));
    assert_eq!(
        v["get_unknown"],
        serde_json::json!([]),
        "rclcpp: empty when undeclared"
    );
    assert_eq!(v["types"], serde_json::json!([3, 4, 0]));

    let set = v["set"].as_array().unwrap();
    let ok: Vec<bool> = set
        .iter()
        .map(|r| r["successful"].as_bool().unwrap())
        .collect();
    assert_eq!(ok, [true, false, false, false], "{v}");
    let reason = |i: usize| set[i]["reason"].as_str().unwrap().to_string();
    assert!(
        reason(1).contains("`kf`") && reason(1).contains("expected double"),
        "{}",
        reason(1)
    );
    assert!(
        reason(2).contains("`mode` cannot change while the node runs"),
        "{}",
        reason(2)
    );
    assert!(
        reason(3).contains("`kp`") && reason(3).contains("out of range"),
        "{}",
        reason(3)
    );
    assert_eq!(v["get_after"], serde_json::json!([[3, 0.15]]));
    assert_eq!(v["atomic"]["successful"], false);
    assert_eq!(
        v["kd_after_atomic"],
        serde_json::json!([[3, 1.25]]),
        "atomic: none applied"
    );
    let changed: Vec<&Value> = v["events"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| !e["changed"].as_array().unwrap().is_empty())
        .collect();
    // The request was sent twice with one header (a retry): answered twice, applied once.
    assert_eq!(v["retry_same_reply"], true, "{v}");
    assert_eq!(changed.len(), 1, "one event for the one accepted set: {v}");
    assert_eq!(changed[0]["changed"], serde_json::json!([["kf", 3, 0.15]]));

    // The status around the set: (cycle, tau_f after the cycle, torque of the cycle).
    let s: Vec<(u64, f64, f64)> = v["status"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| {
            (
                x[0].as_u64().unwrap(),
                x[1].as_f64().unwrap(),
                x[2].as_f64().unwrap(),
            )
        })
        .collect();
    // The first cycle with K_f = 0.15: tau_f was rescaled by 0.075 / 0.15 before it ran.
    let k = s
        .windows(2)
        .position(|w| w[1].0 == w[0].0 + 1 && (w[1].1 / w[0].1 - 0.5).abs() < 0.05)
        .unwrap_or_else(|| {
            panic!(
                "no cycle where tau_f halves: {:?}",
                &s[s.len().saturating_sub(20)..]
            )
        });
    let (before, after) = (s[k], s[k + 1]);
    let jump = (after.2 - before.2).abs();
    // Without the rescaling the torque would jump by (0.15 - 0.075) tau_f: the integral
    // carries the slope torque here (about 1.2 N m), so the jump would be about that.
    let unbumped = 0.075 * before.1.abs();
    assert!(
        unbumped > 0.1,
        "the integral term is large enough to show a bump: {unbumped}"
    );
    // Per-cycle torque changes of the balanced robot, for scale.
    let typical = s[k.saturating_sub(50)..k]
        .windows(2)
        .filter(|w| w[1].0 == w[0].0 + 1)
        .map(|w| (w[1].2 - w[0].2).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "K_f change at cycle {}: torque step {jump:.2e} N m, largest of the 50 cycles before {typical:.2e}, without rescaling {unbumped:.3}",
        after.0
    );
    assert!(
        jump <= typical.max(1e-4) * 3.0 && jump < unbumped / 100.0,
        "torque jumped {jump} N m at the K_f change (typical per-cycle change {typical}, unbumped {unbumped})"
    );
    assert!(
        g.log("balance_controller")
            .contains("parameters changed at run time: kf"),
        "{}",
        g.logs()
    );
}

/// A ros2-client node calling with the RTPS "enhanced" mapping, which rmw_fastrtps uses:
/// no header in the payload, the request identity in a related-sample-identity inline QoS.
mod enhanced {
    use balance_msgs::rcl_interfaces::*;
    use integration_tests::{domain_id, interrupt, spawn_node};
    use ros2_client::{Context, ContextOptions, NodeName, NodeOptions};
    use serde::{Deserialize, Serialize};
    use std::process::Stdio;

    fn call<Q, P>(node: &mut ros2_client::Node, service: &str, srv: &str, request: Q) -> P
    where
        Q: Serialize + for<'de> Deserialize<'de> + Clone + 'static,
        P: Serialize + for<'de> Deserialize<'de> + 'static,
    {
        integration_tests::param_client::call(node, "/balance_controller", service, srv, request)
    }

    #[test]
    fn enhanced_mapping_client_gets_and_sets() {
        let domain = domain_id();
        let mut ctl = spawn_node("balance_controller", domain, &[], Stdio::null());
        let ctx = Context::with_options(ContextOptions::new().domain_id(domain)).unwrap();
        let mut node = ctx
            .new_node(
                NodeName::new("/", "param_probe").unwrap(),
                NodeOptions::new(),
            )
            .unwrap();
        let got: GetParametersResponse = call(
            &mut node,
            "get_parameters",
            "GetParameters",
            GetParametersRequest {
                names: vec!["kp".into()],
            },
        );
        assert_eq!(got.values.len(), 1);
        assert_eq!((got.values[0].type_, got.values[0].double_value), (3, 6.0));
        let set: SetParametersResponse = call(
            &mut node,
            "set_parameters",
            "SetParameters",
            SetParametersRequest {
                parameters: vec![Parameter {
                    name: "kp".into(),
                    value: ParameterValue {
                        type_: 3,
                        double_value: 7.5,
                        ..Default::default()
                    },
                }],
            },
        );
        assert!(set.results[0].successful, "{:?}", set.results);
        let got: GetParametersResponse = call(
            &mut node,
            "get_parameters",
            "GetParameters",
            GetParametersRequest {
                names: vec!["kp".into()],
            },
        );
        assert_eq!(got.values[0].double_value, 7.5);
        assert_eq!(interrupt(&mut ctl), Some(0));
    }
}

/// The requests of rmw_fastrtps (Galactic and later), emulated on raw rustdds from its
/// source (`rmw_request.cpp`): no header, a related sample identity naming the client's
/// response reader (sequence number unknown). Its server answers with (that reader's GUID,
/// the request's sequence number), and its client accepts exactly that.
mod fastrtps {
    use balance_msgs::rcl_interfaces::*;
    use integration_tests::{domain_id, interrupt, spawn_node};
    use rustdds::no_key::DataWriter;
    use rustdds::rpc::SampleIdentity;
    use rustdds::serialization::{CDRDeserializerAdapter, CDRSerializerAdapter};
    use rustdds::with_key::WriteOptionsBuilder;
    use rustdds::{DomainParticipant, SequenceNumber, TopicKind};
    use std::process::Stdio;
    use std::time::{Duration, Instant};

    #[test]
    fn fastrtps_style_request_is_answered_to_the_named_reader() {
        let domain = domain_id();
        let mut ctl = spawn_node("balance_controller", domain, &[], Stdio::null());
        let dp = DomainParticipant::new(domain).unwrap();
        let qos: rustdds::QosPolicies = (&dds_link::qos::parameters()).into();
        let rq = dp
            .create_topic(
                "rq/balance_controller/get_parametersRequest".into(),
                "rcl_interfaces::srv::dds_::GetParameters_Request_".into(),
                &qos,
                TopicKind::NoKey,
            )
            .unwrap();
        let rr = dp
            .create_topic(
                "rr/balance_controller/get_parametersReply".into(),
                "rcl_interfaces::srv::dds_::GetParameters_Response_".into(),
                &qos,
                TopicKind::NoKey,
            )
            .unwrap();
        let w: DataWriter<GetParametersRequest, CDRSerializerAdapter<GetParametersRequest>> = dp
            .create_publisher(&qos)
            .unwrap()
            .create_datawriter_no_key(&rq, Some(qos.clone()))
            .unwrap();
        let sub = dp.create_subscriber(&qos).unwrap();
        let r: rustdds::no_key::SimpleDataReader<
            GetParametersResponse,
            CDRDeserializerAdapter<GetParametersResponse>,
        > = sub
            .create_simple_datareader_no_key(&rr, Some(qos.clone()))
            .unwrap();
        let reader_guid = r.guid();
        let mut answer = None;
        let start = Instant::now();
        'send: while start.elapsed() < Duration::from_secs(30) {
            let opts = WriteOptionsBuilder::new()
                .related_sample_identity(SampleIdentity {
                    writer_guid: reader_guid,
                    sequence_number: SequenceNumber::UNKNOWN,
                })
                .build();
            let request = GetParametersRequest {
                names: vec!["kd".into()],
            };
            let sent = w.write_with_options(request, opts).unwrap();
            let resend = Instant::now();
            while resend.elapsed() < Duration::from_millis(500) {
                r.drain_read_notifications();
                if let Ok(Some(dcc)) = r.try_take_one() {
                    let related = dcc.write_options.related_sample_identity();
                    if related.is_some_and(|x| x.sequence_number == sent.sequence_number) {
                        answer = Some((related, dcc.into_value()));
                        break 'send;
                    }
                }
                std::thread::sleep(Duration::from_millis(5));
            }
        }
        assert_eq!(interrupt(&mut ctl), Some(0));
        let (related, resp) = answer.expect("no reply to the rmw_fastrtps-style request");
        assert_eq!(
            related.map(|x| x.writer_guid),
            Some(reader_guid),
            "answered to the named reader"
        );
        assert_eq!(
            (resp.values[0].type_, resp.values[0].double_value),
            (3, 1.25)
        );
    }
}
