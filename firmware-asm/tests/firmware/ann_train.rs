//! Training, the committed weights file, and the hidden-size choice.

use picsim_firmware_asm::ann::*;

fn committed_text() -> String {
    let p = concat!(env!("CARGO_MANIFEST_DIR"), "/ann/weights.txt");
    std::fs::read_to_string(p).expect("firmware-asm/ann/weights.txt")
}

#[test]
fn retraining_reproduces_committed_weights_byte_for_byte() {
    let net = train(&TrainConfig::default());
    assert_eq!(write_weights(&net), committed_text());
}

#[test]
fn committed_weights_parse_and_decide_table41() {
    let net = parse_weights(&committed_text()).unwrap();
    assert_eq!(net.hidden(), TrainConfig::default().hidden);
    assert_eq!(write_weights(&net), committed_text());
    for s in table41() {
        assert_eq!(net.decide(s.pattern), s.target, "row {:05b}", s.pattern);
    }
    assert!(float_margin(&net, &table41()) > 0.1);
    assert!(net.train_mse.unwrap() < 1e-3);
}

#[test]
fn smallest_accepted_hidden_size_is_the_default() {
    let base = TrainConfig::default();
    let m = measure_hidden(&base, &[1, 2], &[base.seed]);
    assert!(!m[0].accepted(), "H=1 accepted?\n{}", measurement_table(&m));
    assert!(m[1].accepted(), "H=2 rejected\n{}", measurement_table(&m));
    assert_eq!(base.hidden, 2);
    // H = 2 is not a lucky seed: it passes for other seeds too.
    let others = measure_hidden(&base, &[2], &[1, 2, 3, 4]);
    assert!(
        others.iter().all(HiddenMeasurement::accepted),
        "{}",
        measurement_table(&others)
    );
}

#[test]
fn csv_training_set_equals_builtin_table() {
    let mut csv = String::from("X1,X2,X3,X4,X5,Output\n");
    for s in table41() {
        for i in 0..5 {
            csv.push_str(&format!("{},", (s.pattern >> (4 - i)) & 1));
        }
        csv.push_str(match s.target {
            Decision::Straight => "straight\n",
            Decision::Left => "Left\n",
            Decision::Right => "R\n",
            Decision::NoMovement => "No Movement\n",
        });
    }
    let samples = parse_samples_csv(&csv).unwrap();
    assert_eq!(samples, table41());
    let a = train(&TrainConfig {
        samples,
        ..TrainConfig::default()
    });
    assert_eq!(a, train(&TrainConfig::default()));
}

#[test]
fn report_lists_all_inputs_and_error() {
    let net = parse_weights(&committed_text()).unwrap();
    let q = quantize(&net).unwrap();
    let r = report(&net, Some(&q), &table41());
    assert!(
        r.contains("training error (MSE per output, as trained): "),
        "{r}"
    );
    for p in 0..32u8 {
        assert!(r.contains(&format!("\n{p:05b} ")), "missing {p:05b}");
    }
    assert_eq!(r.matches("* ").count(), 14);
    assert!(r.contains("rows flagged: 0"));
}
