//! The parameter services answer as rclcpp's ParameterService does, over a ParamSet.

use balance_msgs::rcl_interfaces::{parameter_type as pt, *};
use node_runtime::param_service as svc;
use node_runtime::{ParamSet, ParamSpec, ParamValue, Range};

fn spec(name: &str, default: ParamValue, range: Range, dynamic: bool) -> ParamSpec {
    ParamSpec {
        name: name.into(),
        ty: default.param_type(),
        default,
        range,
        doc: "what it is",
        dynamic,
    }
}

fn set() -> ParamSet {
    ParamSet::new(vec![
        spec(
            "kf",
            ParamValue::Double(0.075),
            Range::float(0.0, 10.0),
            true,
        ),
        spec(
            "mode",
            ParamValue::String("lockstep".into()),
            Range::OneOf(&["lockstep", "realtime"]),
            false,
        ),
        spec(
            "model.body_mass",
            ParamValue::Double(4.0),
            Range::float(0.0, 100.0),
            true,
        ),
        spec(
            "model.foot.half_length",
            ParamValue::Double(0.06),
            Range::float(0.0, 1.0),
            true,
        ),
        spec("count", ParamValue::Integer(3), Range::int(0, 9), true),
    ])
}

fn param(name: &str, v: ParamValue) -> Parameter {
    Parameter {
        name: name.into(),
        value: svc::to_msg(&v),
    }
}

#[test]
fn get_returns_values_in_order_and_nothing_for_an_undeclared_name() {
    let s = set();
    let r = svc::get(
        &s,
        &GetParametersRequest {
            names: vec!["count".into(), "kf".into()],
        },
    );
    assert_eq!(r.values.len(), 2);
    assert_eq!(
        (r.values[0].type_, r.values[0].integer_value),
        (pt::INTEGER, 3)
    );
    assert_eq!(
        (r.values[1].type_, r.values[1].double_value),
        (pt::DOUBLE, 0.075)
    );
    let r = svc::get(
        &s,
        &GetParametersRequest {
            names: vec!["kf".into(), "nope".into()],
        },
    );
    assert!(
        r.values.is_empty(),
        "rclcpp answers an empty list when a name is undeclared"
    );
    let t = svc::get_types(
        &s,
        &GetParameterTypesRequest {
            names: vec!["mode".into(), "nope".into()],
        },
    );
    assert_eq!(t.types, vec![pt::STRING, pt::NOT_SET]);
}

#[test]
fn list_follows_rclcpp_prefix_and_depth_rules() {
    let s = set();
    let list = |prefixes: &[&str], depth: u64| {
        svc::list(
            &s,
            &ListParametersRequest {
                prefixes: prefixes.iter().map(|p| p.to_string()).collect(),
                depth,
            },
        )
        .result
    };
    let all = list(&[], 0);
    assert_eq!(
        all.names,
        [
            "kf",
            "mode",
            "model.body_mass",
            "model.foot.half_length",
            "count"
        ]
    );
    assert_eq!(all.prefixes, ["model", "model.foot"]);
    assert_eq!(list(&[], 1).names, ["kf", "mode", "count"]);
    assert_eq!(
        list(&[], 2).names,
        ["kf", "mode", "model.body_mass", "count"]
    );
    assert_eq!(list(&["model"], 1).names, ["model.body_mass"]);
    assert_eq!(
        list(&["model"], 0).names,
        ["model.body_mass", "model.foot.half_length"]
    );
    // A prefix must end at a separator: `mod` is not a prefix of `model.body_mass`, and a
    // full name lists itself.
    assert!(list(&["mod"], 0).names.is_empty());
    assert_eq!(list(&["kf"], 0).names, ["kf"]);
}

#[test]
fn describe_gives_type_doc_range_and_read_only() {
    let s = set();
    let r = svc::describe(
        &s,
        &DescribeParametersRequest {
            names: vec!["kf".into(), "mode".into(), "count".into()],
        },
    );
    let [kf, mode, count] = &r.descriptors[..] else {
        panic!("{r:?}")
    };
    assert_eq!(
        (kf.type_, kf.read_only, kf.description.as_str()),
        (pt::DOUBLE, false, "what it is")
    );
    assert_eq!(kf.floating_point_range[0].from_value, 0.0);
    assert_eq!(kf.floating_point_range[0].to_value, 10.0);
    assert!(mode.read_only);
    assert_eq!(mode.additional_constraints, "one of lockstep | realtime");
    assert_eq!(
        (
            count.integer_range[0].from_value,
            count.integer_range[0].to_value
        ),
        (0, 9)
    );
    let r = svc::describe(
        &s,
        &DescribeParametersRequest {
            names: vec!["nope".into()],
        },
    );
    assert!(r.descriptors.is_empty());
}

#[test]
fn set_validates_like_the_loader_and_refuses_with_a_reason() {
    let mut s = set();
    let req = SetParametersRequest {
        parameters: vec![
            param("kf", ParamValue::Double(0.2)),
            param("kf", ParamValue::String("high".into())),
            param("model.body_mass", ParamValue::Double(-1.0)),
            param("mode", ParamValue::String("realtime".into())),
            param("kff", ParamValue::Double(1.0)),
            param("model.body_mass", ParamValue::Integer(5)), // rclcpp: no type change
            param("count", ParamValue::Double(f64::NAN)),
            Parameter {
                name: "kf".into(),
                value: ParameterValue::default(),
            }, // NOT_SET
        ],
    };
    let (r, changed) = svc::set_each(&mut s, &req);
    let ok: Vec<bool> = r.results.iter().map(|r| r.successful).collect();
    assert_eq!(ok, [true, false, false, false, false, false, false, false]);
    let reasons: Vec<&str> = r.results.iter().map(|r| r.reason.as_str()).collect();
    assert!(
        reasons[1].contains("`kf`") && reasons[1].contains("wrong type: expected double"),
        "{}",
        reasons[1]
    );
    assert!(
        reasons[2].contains("out of range: expected a finite number in [0, 100]"),
        "{}",
        reasons[2]
    );
    assert!(
        reasons[3].contains("`mode` cannot change while the node runs"),
        "{}",
        reasons[3]
    );
    assert!(
        reasons[4].contains("unknown parameter `kff`") && reasons[4].contains("did you mean `kf`"),
        "{}",
        reasons[4]
    );
    assert!(
        reasons[5].contains("`model.body_mass`")
            && reasons[5].contains("5 (integer)")
            && reasons[5].contains("wrong type: expected double"),
        "{}",
        reasons[5]
    );
    assert!(
        reasons[6].contains("`count`") && reasons[6].contains("expected integer"),
        "{}",
        reasons[6]
    );
    assert!(reasons[7].contains("PARAMETER_NOT_SET"), "{}", reasons[7]);
    assert_eq!(s.get("kf"), Some(&ParamValue::Double(0.2)));
    assert_eq!(s.get("model.body_mass"), Some(&ParamValue::Double(4.0)));
    assert_eq!(s.get("mode"), Some(&ParamValue::String("lockstep".into())));
    let names: Vec<&str> = changed.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["kf"]);
    assert_eq!(changed[0].value.type_, pt::DOUBLE);
}

#[test]
fn set_atomically_changes_all_or_nothing() {
    let mut s = set();
    let bad = SetParametersAtomicallyRequest {
        parameters: vec![
            param("kf", ParamValue::Double(0.5)),
            param("count", ParamValue::Integer(99)),
        ],
    };
    let (r, changed) = svc::set_atomically(&mut s, &bad);
    assert!(!r.result.successful);
    assert!(r.result.reason.contains("`count`"), "{}", r.result.reason);
    assert!(changed.is_empty());
    assert_eq!(
        s.get("kf"),
        Some(&ParamValue::Double(0.075)),
        "nothing applied"
    );
    let good = SetParametersAtomicallyRequest {
        parameters: vec![
            param("kf", ParamValue::Double(0.5)),
            param("count", ParamValue::Integer(7)),
        ],
    };
    let (r, changed) = svc::set_atomically(&mut s, &good);
    assert!(r.result.successful, "{}", r.result.reason);
    assert_eq!(changed.len(), 2);
    assert_eq!(s.get("count"), Some(&ParamValue::Integer(7)));
}

#[test]
fn values_round_trip_through_the_message() {
    for v in [
        ParamValue::Bool(true),
        ParamValue::Integer(-4),
        ParamValue::Double(1.5),
        ParamValue::String("x".into()),
        ParamValue::BoolArray(vec![true, false]),
        ParamValue::IntegerArray(vec![1, 2]),
        ParamValue::DoubleArray(vec![0.5]),
        ParamValue::StringArray(vec!["a".into()]),
    ] {
        let m = svc::to_msg(&v);
        assert_eq!(m.type_, svc::type_byte(v.param_type()));
        assert_eq!(svc::from_msg("p", &m).unwrap(), v);
    }
    let bytes = ParameterValue {
        type_: pt::BYTE_ARRAY,
        ..Default::default()
    };
    assert!(svc::from_msg("p", &bytes).is_err());
}
