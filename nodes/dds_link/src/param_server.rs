//! A node's six parameter services and `/parameter_events` on DDS, answering clients of
//! both service mappings ROS 2 uses on DDS:
//!
//! - **rmw_cyclonedds** (and so rclpy/rclcpp on Cyclone): the request and reply payloads
//!   start with a 16-byte header `{ u64 client id, i64 sequence number }` that the server
//!   echoes; no inline QoS.
//! - **rmw_fastrtps** (the RTPS "enhanced" mapping, also ros2-client's): no header; the
//!   request carries a related-sample-identity inline QoS, and the reply must carry the
//!   request's own sample identity (writer GUID, sequence number) in that parameter.
//!
//! rmw_fastrtps (since Galactic) puts its response reader's GUID in the request's related
//! sample identity and its server answers with (that GUID, the request's sequence number);
//! older clients and ros2-client's "enhanced" client send no identity and expect (request
//! writer GUID, sequence number). A request with an identity is read without a header; one
//! without is read with the Cyclone header if it decodes exactly that way, else without.
//! The logic of each service is in [`node_runtime::param_service`]. The
//! topics are `rq/<node>/<service>Request` and `rr/<node>/<service>Reply` with types
//! `rcl_interfaces::srv::dds_::<Service>_Request_`/`_Response_`, as rmw names them.
//! The endpoints are listed with the node in `ros_discovery_info` (through our patch of
//! ros2-client, `vendor/ros2-client/PATCHED.md`), so `ros2 node info` shows the services.

use crate::raw_reader::{RawAdapter, RawSample};
use crate::{LinkError, Publisher, RosNode};
use balance_msgs::rcl_interfaces::*;
use balance_msgs::{cdr, RosMessage};
use node_runtime::logging::Repeated;
use node_runtime::param_service as svc;
use node_runtime::ParamSet;
use rustdds::no_key::{DataWriter, SerializerAdapter, SimpleDataReader};
use rustdds::rpc::SampleIdentity;
use rustdds::with_key::WriteOptionsBuilder;
use rustdds::{QosPolicies, RepresentationIdentifier, TopicKind, GUID};
use serde::de::DeserializeOwned;

/// Length of rmw_cyclonedds' request/reply header.
const CYCLONE_HEADER: usize = 16;

/// A reply body, passed to DDS as it is (rustdds writes the encapsulation header).
#[derive(Debug)]
pub struct RawReply(Vec<u8>);

/// The pass-through serializer of [`RawReply`].
pub struct RawReplyAdapter;

impl SerializerAdapter<RawReply> for RawReplyAdapter {
    type Error = std::convert::Infallible;
    fn output_encoding() -> RepresentationIdentifier {
        RepresentationIdentifier::CDR_LE
    }
    fn to_bytes(value: &RawReply) -> Result<rustdds::bytes::Bytes, Self::Error> {
        Ok(rustdds::bytes::Bytes::copy_from_slice(&value.0))
    }
}

/// The six services of `rcl_interfaces`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Service {
    DescribeParameters,
    GetParameterTypes,
    GetParameters,
    ListParameters,
    SetParameters,
    SetParametersAtomically,
}

impl Service {
    pub const ALL: [Service; 6] = [
        Service::DescribeParameters,
        Service::GetParameterTypes,
        Service::GetParameters,
        Service::ListParameters,
        Service::SetParameters,
        Service::SetParametersAtomically,
    ];

    /// The service's name under the node (`/<node>/<name>`).
    pub fn name(self) -> &'static str {
        match self {
            Service::DescribeParameters => "describe_parameters",
            Service::GetParameterTypes => "get_parameter_types",
            Service::GetParameters => "get_parameters",
            Service::ListParameters => "list_parameters",
            Service::SetParameters => "set_parameters",
            Service::SetParametersAtomically => "set_parameters_atomically",
        }
    }

    /// DDS type names of request and response.
    fn dds_types(self) -> (String, String) {
        fn of<Q: RosMessage, P: RosMessage>() -> (String, String) {
            (Q::dds_type_name(), P::dds_type_name())
        }
        match self {
            Service::DescribeParameters => {
                of::<DescribeParametersRequest, DescribeParametersResponse>()
            }
            Service::GetParameterTypes => {
                of::<GetParameterTypesRequest, GetParameterTypesResponse>()
            }
            Service::GetParameters => of::<GetParametersRequest, GetParametersResponse>(),
            Service::ListParameters => of::<ListParametersRequest, ListParametersResponse>(),
            Service::SetParameters => of::<SetParametersRequest, SetParametersResponse>(),
            Service::SetParametersAtomically => {
                of::<SetParametersAtomicallyRequest, SetParametersAtomicallyResponse>()
            }
        }
    }
}

struct Endpoint {
    service: Service,
    reader: SimpleDataReader<RawSample, RawAdapter>,
    writer: DataWriter<RawReply, RawReplyAdapter>,
}

/// The parameter services of one node, with the node's parameter store they answer from.
pub struct ParamServer {
    set: ParamSet,
    endpoints: Vec<Endpoint>,
    events: Publisher<ParameterEvent>,
    fqn: String,
    /// Requests answered.
    pub served: u64,
    bad: Repeated,
    polled: std::time::Instant,
    /// The newest Cyclone-framed requests answered (service, 16-byte header, reply): a
    /// client that retries a request with the same header (its client id and sequence
    /// number) gets the same reply again and the request runs once, so a retried set is
    /// not applied (and announced) twice.
    answered: std::collections::VecDeque<(Service, Vec<u8>, Vec<u8>)>,
}

/// How many answered requests [`ParamServer`] remembers for retries.
const ANSWERED: usize = 64;

/// How often [`ParamServer::poll_due`] looks at the services: parameter requests are rare,
/// and looking every 10 ms keeps six reader checks off each 1 kHz cycle.
pub const POLL_PERIOD: std::time::Duration = std::time::Duration::from_millis(10);

/// How a request payload is framed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Framing {
    /// rmw_cyclonedds: a 16-byte header before the request, echoed before the reply.
    CycloneHeader,
    /// The enhanced mapping: the payload is the request; the identity travels in inline QoS.
    Plain,
}

/// Decodes the request body (no encapsulation header) under the first framing that reads
/// it exactly, answers it with `f`, and returns the reply body (header included) and the
/// framing used.
fn answer<Q: RosMessage + DeserializeOwned, P: RosMessage>(
    body: &[u8],
    has_identity: bool,
    f: impl FnOnce(Q) -> P,
) -> Result<(Vec<u8>, Framing), String> {
    let framings: &[Framing] = if has_identity {
        &[Framing::Plain]
    } else {
        &[Framing::CycloneHeader, Framing::Plain]
    };
    let mut last = String::new();
    for &framing in framings {
        let (header, rest) = match framing {
            Framing::CycloneHeader if body.len() < CYCLONE_HEADER => continue,
            Framing::CycloneHeader => body.split_at(CYCLONE_HEADER),
            Framing::Plain => body.split_at(0),
        };
        match cdr::decode_body_exact::<Q>(rest) {
            Ok(request) => {
                let reply =
                    cdr::encode(&f(request)).map_err(|e| format!("{}: {e}", P::TYPE_NAME))?;
                let mut out = Vec::with_capacity(header.len() + reply.len());
                out.extend_from_slice(header);
                // Our own encoding: its 4-byte header is replaced by the request's.
                out.extend_from_slice(reply.get(4..).unwrap_or_default());
                return Ok((out, framing));
            }
            Err(e) => last = format!("{:?} framing: {e}", framing),
        }
    }
    Err(format!(
        "{} bytes do not decode as {} ({last})",
        body.len(),
        Q::TYPE_NAME
    ))
}

impl ParamServer {
    /// Creates the services of `node` over `set` (the node's loaded parameters) and
    /// announces them on `/parameter_events` as `new_parameters`, as rclcpp does when it
    /// declares them.
    pub fn new(node: &mut RosNode, set: ParamSet) -> Result<Self, LinkError> {
        let qos = crate::qos::parameters();
        let dds_qos: QosPolicies = (&qos.0).into();
        let fqn = node.fqn().to_string();
        let participant = node.context.domain_participant().clone();
        let err = |topic: &str, e: String| LinkError::Topic {
            topic: topic.to_string(),
            message: e,
        };
        let subscriber = participant
            .create_subscriber(&dds_qos)
            .map_err(|e| err("parameter services", format!("{e:?}")))?;
        let publisher = participant
            .create_publisher(&dds_qos)
            .map_err(|e| err("parameter services", format!("{e:?}")))?;
        let base = if fqn == "/" {
            String::new()
        } else {
            fqn.clone()
        };
        let mut endpoints = Vec::new();
        for service in Service::ALL {
            let (req_type, resp_type) = service.dds_types();
            let rq = format!("rq{base}/{}Request", service.name());
            let rr = format!("rr{base}/{}Reply", service.name());
            let rq_topic = participant
                .create_topic(rq.clone(), req_type, &dds_qos, TopicKind::NoKey)
                .map_err(|e| err(&rq, format!("{e:?}")))?;
            let rr_topic = participant
                .create_topic(rr.clone(), resp_type, &dds_qos, TopicKind::NoKey)
                .map_err(|e| err(&rr, format!("{e:?}")))?;
            let reader = subscriber
                .create_simple_datareader_no_key::<RawSample, RawAdapter>(
                    &rq_topic,
                    Some(dds_qos.clone()),
                )
                .map_err(|e| err(&rq, format!("{e:?}")))?;
            let writer = publisher
                .create_datawriter_no_key::<RawReply, RawReplyAdapter>(
                    &rr_topic,
                    Some(dds_qos.clone()),
                )
                .map_err(|e| err(&rr, format!("{e:?}")))?;
            node.node.add_reader(ros2_client::Gid::from(reader.guid()));
            node.node
                .add_writer(ros2_client::Gid::from(rustdds::RTPSEntity::guid(&writer)));
            endpoints.push(Endpoint {
                service,
                reader,
                writer,
            });
        }
        let events = node.publisher::<ParameterEvent>("/parameter_events", qos)?;
        let server = Self {
            set,
            endpoints,
            events,
            fqn,
            served: 0,
            bad: Repeated::default(),
            polled: std::time::Instant::now(),
            answered: std::collections::VecDeque::with_capacity(ANSWERED),
        };
        server.publish_event(svc::all_parameters(&server.set), Vec::new());
        Ok(server)
    }

    /// The current parameters, with every accepted set applied.
    pub fn params(&self) -> &ParamSet {
        &self.set
    }

    fn publish_event(&self, new: Vec<Parameter>, changed: Vec<Parameter>) {
        let msg = svc::event(&self.fqn, crate::wall_ns().max(0) as u64, new, changed);
        if let Err(e) = self.events.publish(msg) {
            log::warn!("publishing /parameter_events: {e:?}");
        }
    }

    /// [`Self::poll`] if [`POLL_PERIOD`] has passed since the last look, else nothing.
    pub fn poll_due(&mut self) -> Vec<String> {
        if self.polled.elapsed() < POLL_PERIOD {
            return Vec::new();
        }
        self.polled = std::time::Instant::now();
        self.poll()
    }

    /// Answers every waiting request (sets change [`Self::params`]). Returns the names of
    /// the parameters that changed, for the node to apply; they are also published on
    /// `/parameter_events`. Never blocks.
    pub fn poll(&mut self) -> Vec<String> {
        let mut changed: Vec<Parameter> = Vec::new();
        for i in 0..self.endpoints.len() {
            if let Some(ep) = self.endpoints.get(i) {
                ep.reader.drain_read_notifications();
            }
            while let Some(ep) = self.endpoints.get(i) {
                let dcc = match ep.reader.try_take_one() {
                    Ok(Some(d)) => d,
                    Ok(None) => break,
                    Err(e) => {
                        self.report(ep.service, format!("cannot read the request: {e:?}"));
                        break;
                    }
                };
                let related = dcc.write_options.related_sample_identity();
                // rmw_fastrtps answers to the response reader the client named, else to
                // the request's writer.
                let reply_to = SampleIdentity {
                    writer_guid: related
                        .map(|r| r.writer_guid)
                        .filter(|g| *g != GUID::GUID_UNKNOWN)
                        .unwrap_or(dcc.writer_guid),
                    sequence_number: dcc.sequence_number,
                };
                let service = ep.service;
                let data = dcc.into_value().data;
                let header = data.get(4..4 + CYCLONE_HEADER).map(<[u8]>::to_vec);
                let retried = header.as_ref().and_then(|h| {
                    self.answered
                        .iter()
                        .find(|(s, a, _)| *s == service && a == h)
                        .map(|(_, _, reply)| (reply.clone(), Framing::CycloneHeader))
                });
                let r = match retried {
                    Some(cached) => Ok(cached),
                    None => handle(
                        service,
                        &data,
                        related.is_some(),
                        &mut self.set,
                        &mut changed,
                    ),
                };
                if let (Ok((reply, Framing::CycloneHeader)), Some(h)) = (&r, header) {
                    if !self
                        .answered
                        .iter()
                        .any(|(s, a, _)| *s == service && *a == h)
                    {
                        if self.answered.len() == ANSWERED {
                            self.answered.pop_front();
                        }
                        self.answered.push_back((service, h, reply.clone()));
                    }
                }
                let Some(ep) = self.endpoints.get(i) else {
                    break;
                };
                let written = r.and_then(|(reply, framing)| {
                    let w = match framing {
                        Framing::Plain => {
                            let opts = WriteOptionsBuilder::new()
                                .related_sample_identity(reply_to)
                                .build();
                            ep.writer
                                .write_with_options(RawReply(reply), opts)
                                .map(|_| ())
                        }
                        Framing::CycloneHeader => ep.writer.write(RawReply(reply), None),
                    };
                    w.map_err(|e| format!("cannot send the reply: {e:?}"))
                });
                match written {
                    Ok(()) => self.served += 1,
                    Err(why) => self.report(service, why),
                }
            }
        }
        let names = changed.iter().map(|p| p.name.clone()).collect();
        if !changed.is_empty() {
            self.publish_event(Vec::new(), changed);
        }
        names
    }

    fn report(&mut self, service: Service, why: String) {
        if let Some(n) = self.bad.hit() {
            log::error!(
                "{}/{}: {why} ({n} failed requests so far)",
                self.fqn,
                service.name()
            );
        }
    }
}

/// The reply body for one request payload (with its 4-byte encapsulation header).
fn handle(
    service: Service,
    data: &[u8],
    has_identity: bool,
    set: &mut ParamSet,
    changed: &mut Vec<Parameter>,
) -> Result<(Vec<u8>, Framing), String> {
    let body = match data.split_first_chunk::<4>() {
        Some((header, body)) if header[..2] == cdr::CDR_LE_HEADER[..2] => body,
        _ => {
            return Err(format!(
                "request payload {:02x?}…: expected little-endian CDR",
                data.get(..4).unwrap_or(data)
            ))
        }
    };
    let id = has_identity;
    match service {
        Service::GetParameters => answer(body, id, |q| svc::get(set, &q)),
        Service::GetParameterTypes => answer(body, id, |q| svc::get_types(set, &q)),
        Service::ListParameters => answer(body, id, |q| svc::list(set, &q)),
        Service::DescribeParameters => answer(body, id, |q| svc::describe(set, &q)),
        Service::SetParameters => answer(body, id, |q| {
            let (r, c) = svc::set_each(set, &q);
            changed.extend(c);
            r
        }),
        Service::SetParametersAtomically => answer(body, id, |q| {
            let (r, c) = svc::set_atomically(set, &q);
            changed.extend(c);
            r
        }),
    }
}
