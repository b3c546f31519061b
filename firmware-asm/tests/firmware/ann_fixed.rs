//! The fixed-point model against the float network, exhaustively.

use picsim_firmware_asm::ann::*;

fn nets() -> (TrainedNet, FixedNet) {
    let p = concat!(env!("CARGO_MANIFEST_DIR"), "/ann/weights.txt");
    let net = parse_weights(&std::fs::read_to_string(p).unwrap()).unwrap();
    let q = quantize(&net).unwrap();
    (net, q)
}

#[test]
fn float_and_fixed_agree_on_all_32_inputs() {
    let (net, q) = nets();
    for p in 0..32u8 {
        assert_eq!(q.decide(p), net.decide(p), "input {p:05b}");
    }
}

#[test]
fn table41_rows_decide_as_the_paper_with_margin() {
    let (_, q) = nets();
    for s in table41() {
        let t = q.forward(s.pattern);
        assert_eq!(t.decision, s.target, "row {:05b}: {t:?}", s.pattern);
    }
    assert!(fixed_margin(&q, &table41()) >= REQUIRED_MARGIN);
}

#[test]
fn fixed_outputs_track_float_outputs() {
    let (net, q) = nets();
    let mut worst: f64 = 0.0;
    for p in 0..32u8 {
        let (h, o) = net.forward(p);
        let t = q.forward(p);
        for (j, hj) in h.iter().enumerate() {
            worst = worst.max((f64::from(t.hidden_act[j]) / 128.0 - hj).abs());
        }
        for (a, ok) in t.out_act.iter().zip(o) {
            worst = worst.max((f64::from(*a) / 128.0 - ok).abs());
        }
    }
    assert!(worst < 0.1, "fixed vs float activation difference {worst}");
}

#[test]
fn trace_is_internally_consistent() {
    let (_, q) = nets();
    let tab = tanh_table();
    for p in 0..32u8 {
        let t = q.forward(p);
        for j in 0..q.hidden() {
            let mut acc = i16::from(q.hidden_bias[j]);
            for i in 0..5 {
                if p >> (4 - i) & 1 == 1 {
                    acc += i16::from(q.hidden_w[j][i]);
                }
            }
            assert_eq!(t.hidden_acc[j], acc);
            assert_eq!(t.hidden_idx[j], sat8(acc));
            assert_eq!(t.hidden_act[j], tab[t.hidden_idx[j] as u8 as usize]);
        }
        for k in 0..3 {
            let mut acc = i32::from(q.out_bias[k]) * 128;
            for j in 0..q.hidden() {
                acc += i32::from(t.hidden_act[j]) * i32::from(q.out_w[k][j]);
            }
            assert_eq!(i32::from(t.out_acc[k]), acc, "no 16-bit overflow");
            assert_eq!(t.out_idx[k], (acc >> 7).clamp(-128, 127) as i8);
            assert_eq!(t.out_act[k], tab[t.out_idx[k] as u8 as usize]);
        }
        assert_eq!(t.decision, decide_by(t.out_act, THRESHOLD_Q));
        // The integer threshold is exactly "above 0.8".
        for k in 0..3 {
            assert_eq!(
                t.out_act[k] > THRESHOLD_Q,
                f64::from(t.out_act[k]) / 128.0 > 0.8
            );
        }
    }
}
