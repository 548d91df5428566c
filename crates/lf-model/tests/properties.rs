//! Properties over generated input: number text round-trips, the readers never panic, and
//! mutated bundles are either read or rejected with an error.

use lf_model::bundle::{self, BundleContents, Limits};
use proptest::prelude::*;

fn sample_bundle() -> Vec<u8> {
    let manifest = serde_json::json!({"dependencies": [], "version": "1.0", "name": "b"});
    let root = br#"{"parameter":{"struct":{}},"link":"lib","clientData":{}}"#.to_vec();
    bundle::write(&BundleContents {
        manifest,
        state_machines: vec![("a".to_string(), root)],
        resources: vec![("icon.svg".to_string(), b"<svg/>".to_vec())],
    })
    .unwrap()
}

proptest! {
    #[test]
    fn number_text_round_trips(bits in any::<u64>()) {
        let value = f64::from_bits(bits);
        prop_assume!(value.is_finite());
        let text = lf_model::number::format(value);
        let back: f64 = text.parse().unwrap();
        prop_assert!(back == value || (back == 0.0 && value == 0.0), "{value} -> {text}");
        // And it is what serde_json reads too.
        let json: serde_json::Value = serde_json::from_str(&text).unwrap();
        prop_assert_eq!(json.as_f64(), Some(back));
    }

    #[test]
    fn from_json_never_panics(bytes in proptest::collection::vec(any::<u8>(), 0..200)) {
        let _ = lf_model::from_json(&bytes);
    }

    #[test]
    fn mutated_bundles_are_read_or_rejected(
        flips in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..8),
        cut in any::<prop::sample::Index>(),
        truncate in any::<bool>(),
    ) {
        let mut bytes = sample_bundle();
        for (index, byte) in flips {
            let i = index.index(bytes.len());
            bytes[i] ^= byte | 1;
        }
        if truncate {
            let len = cut.index(bytes.len());
            bytes.truncate(len);
        }
        if let Ok(contents) = bundle::read(&bytes, &Limits::default()) {
            // Whatever was accepted can be written again.
            prop_assert!(bundle::write(&contents).is_ok());
        }
    }
}

#[test]
fn sample_bundle_json_reads_and_writes_back() {
    let sample = sample_bundle();
    let contents = bundle::read(&sample, &Limits::default()).unwrap();
    for (_, json) in &contents.state_machines {
        let root = lf_model::from_json(json).unwrap();
        assert_eq!(lf_model::to_json(&root).as_bytes(), json.as_slice());
    }
}
