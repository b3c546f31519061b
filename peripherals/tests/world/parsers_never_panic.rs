//! Property tests: the text parsers return errors, never panic, and keep
//! their error positions inside the input.

use picsim_peripherals::{Board, Maze};
use proptest::prelude::*;

fn maze_words() -> impl Strategy<Value = String> {
    let word = prop_oneof![
        Just("size".to_string()),
        Just("start".to_string()),
        Just("goal".to_string()),
        Just("wall".to_string()),
        Just("path".to_string()),
        Just("box".to_string()),
        Just("#".to_string()),
        Just("\n".to_string()),
        (-50i32..2000).prop_map(|v| v.to_string()),
        "[a-z0-9.=-]{1,4}",
    ];
    prop::collection::vec(word, 0..40).prop_map(|w| w.join(" "))
}

proptest! {
    #![proptest_config(crate::proptest_config(256))]

    #[test]
    fn maze_parser_is_total(text in maze_words()) {
        if let Err(e) = Maze::parse("p", &text) {
            prop_assert!(e.line <= text.lines().count().max(1));
        }
    }

    #[test]
    fn board_parser_is_total(lines in prop::collection::vec("[\\[\\]a-z_ =0-9.#]{0,24}", 0..12)) {
        let text = lines.join("\n");
        if let Err(picsim_peripherals::BoardError::Syntax { line, .. }) = Board::parse("p", &text) {
            prop_assert!(line <= lines.len());
        }
    }
}
