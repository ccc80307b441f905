//! No input makes the scene parser panic: random bytes, and the built-in
//! scenes with random bytes overwritten, inserted or cut.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use eddy_scene::{BUILTINS, Scene};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn random_text_is_an_error_or_a_scene(text in "\\PC{0,200}") {
        let _ = Scene::parse(&text, "random.toml");
    }

    #[test]
    fn mutated_builtins_are_errors_or_scenes(
        which in 0usize..BUILTINS.len(),
        at in 0usize..2000,
        cut in 0usize..40,
        insert in "[-0-9.eE\\[\\]{}=,\"a-z \\n]{0,12}",
    ) {
        let source = BUILTINS[which].1;
        let at = at % source.len();
        let at = (0..=at).rev().find(|&i| source.is_char_boundary(i)).unwrap_or(0);
        let end = (at + cut).min(source.len());
        let end = (end..=source.len()).find(|&i| source.is_char_boundary(i)).unwrap_or(source.len());
        let mutated = format!("{}{}{}", &source[..at], insert, &source[end..]);
        if let Err(e) = Scene::parse(&mutated, "mutated.toml") {
            // A located error always points inside the text.
            prop_assert!(e.line >= 1 && e.line <= mutated.lines().count().max(1) + 1, "{e}");
            let _ = e.to_string();
        }
    }
}
