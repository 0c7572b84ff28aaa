//! Arbitrary bytes as a `Commander` sample: decoded and validated without a panic, whatever
//! they are.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = balance_msgs::validate::decode_checked::<balance_msgs::Commander>(data);
});
