//! "Did you mean": the closest of the words a key or a value could have
//! been, for a misspelt one.

/// The option closest to `word` by edit distance, if it is close enough
/// to be a misspelling: at most a third of the longer word's letters, rounded up (and
/// at least one, at most three) changed, inserted or deleted.
pub(crate) fn closest<'a>(
    word: &str,
    options: impl IntoIterator<Item = &'a str>,
) -> Option<&'a str> {
    options
        .into_iter()
        .map(|o| (edit_distance(word, o), o))
        .filter(|&(d, o)| {
            d > 0 && d <= (word.chars().count().max(o.chars().count()).div_ceil(3)).clamp(1, 3)
        })
        .min_by_key(|&(d, _)| d)
        .map(|(_, o)| o)
}

/// `message` with "; did you mean `x`?" added where it is serde's "unknown
/// field `w`, expected one of `a`, `b`…" (or "unknown variant") and `w`
/// is a misspelling of one of them.
pub(crate) fn did_you_mean(message: &str) -> String {
    let Some(rest) = message
        .strip_prefix("unknown field `")
        .or_else(|| message.strip_prefix("unknown variant `"))
    else {
        return message.to_owned();
    };
    let Some((word, rest)) = rest.split_once('`') else {
        return message.to_owned();
    };
    let options: Vec<&str> = rest.split('`').skip(1).step_by(2).collect();
    match closest(word, options) {
        Some(best) => format!("{message}; did you mean `{best}`?"),
        None => message.to_owned(),
    }
}

/// Levenshtein distance, by characters.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let above = row[j + 1];
            row[j + 1] = (above + 1)
                .min(row[j] + 1)
                .min(diagonal + usize::from(ca != cb));
            diagonal = above;
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances_are_levenshtein() {
        assert_eq!(edit_distance("spaceing", "spacing"), 1);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(edit_distance("same", "same"), 0);
    }

    #[test]
    fn suggestions_are_close_words_only() {
        assert_eq!(
            closest("visocity", ["viscosity", "spacing"]),
            Some("viscosity")
        );
        assert_eq!(
            closest("leapfrog", ["leap-frog", "symplectic-euler"]),
            Some("leap-frog")
        );
        assert_eq!(closest("banana", ["viscosity", "spacing"]), None);
        assert_eq!(closest("x", ["y", "z"]), Some("y"));
    }

    #[test]
    fn serde_messages_get_a_suggestion() {
        let m = "unknown field `spaceing`, expected one of `name`, `rest_density`, `spacing`, `h`";
        assert!(did_you_mean(m).ends_with("; did you mean `spacing`?"));
        let v = "unknown variant `tiat`, expected `linear` or `tait`";
        assert!(
            did_you_mean(v).ends_with("did you mean `tait`?"),
            "{}",
            did_you_mean(v)
        );
        let far = "unknown field `zzzzzz`, expected one of `name`, `spacing`";
        assert_eq!(did_you_mean(far), far);
    }
}
