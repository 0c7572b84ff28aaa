//! CDR (little-endian, XCDR1) encoding of messages, as rmw and rosbag2 store them:
//! a 4-byte encapsulation header `00 01 00 00` followed by the CDR body. This is the same
//! encoder (`cdr-encoding`) that rustdds uses on the wire.

use byteorder::LittleEndian;
use serde::{de::DeserializeOwned, Serialize};

/// The encapsulation header of little-endian plain CDR.
pub const CDR_LE_HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// Why bytes could not be encoded or decoded.
#[derive(Debug, thiserror::Error)]
pub enum CdrError {
    #[error("CDR payload of {len} bytes is shorter than the 4-byte encapsulation header")]
    TooShort { len: usize },
    #[error("unsupported CDR encapsulation {header:02x?}: expected little-endian CDR 00 01 00 00")]
    Encapsulation { header: [u8; 4] },
    #[error("CDR encoding failed: {0}")]
    Encode(String),
    #[error("CDR decoding failed: {0}")]
    Decode(String),
}

/// Encodes `msg` with the encapsulation header.
pub fn encode<T: Serialize>(msg: &T) -> Result<Vec<u8>, CdrError> {
    let body = cdr_encoding::to_vec::<T, LittleEndian>(msg)
        .map_err(|e| CdrError::Encode(e.to_string()))?;
    let mut out = Vec::with_capacity(body.len() + 4);
    out.extend_from_slice(&CDR_LE_HEADER);
    out.extend_from_slice(&body);
    Ok(out)
}

/// Decodes bytes written by [`encode`] (or any little-endian CDR writer).
pub fn decode<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, CdrError> {
    let Some((&header, body)) = bytes.split_first_chunk::<4>() else {
        return Err(CdrError::TooShort { len: bytes.len() });
    };
    if header[..2] != CDR_LE_HEADER[..2] {
        return Err(CdrError::Encapsulation { header });
    }
    let (value, _consumed) = cdr_encoding::from_bytes::<T, LittleEndian>(body)
        .map_err(|e| CdrError::Decode(e.to_string()))?;
    Ok(value)
}

/// Decodes a little-endian CDR body (no encapsulation header) that must hold exactly one
/// `T`: at most 3 bytes of padding may follow it. For payloads whose framing is not
/// known in advance (a service request with or without rmw_cyclonedds' header), where a
/// decode that leaves bytes over means the framing guess was wrong.
pub fn decode_body_exact<T: DeserializeOwned>(body: &[u8]) -> Result<T, CdrError> {
    let (value, consumed) = cdr_encoding::from_bytes::<T, LittleEndian>(body)
        .map_err(|e| CdrError::Decode(e.to_string()))?;
    if body.len() - consumed.min(body.len()) > 3 {
        return Err(CdrError::Decode(format!(
            "{} bytes left over after the message ({consumed} of {} used)",
            body.len() - consumed,
            body.len()
        )));
    }
    Ok(value)
}
