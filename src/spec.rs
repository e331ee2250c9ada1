//! The `NAME[:KEY=VALUE]...` form in which a benchmark scene (`bench -b`) and a
//! material of `shadelab brdf` are written on the command line: one parser for both.

/// What is wrong with a spec's options.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SpecError {
    /// A part that is not `KEY=VALUE`.
    #[error("`{part}` in `{spec}` is not KEY=VALUE")]
    NotKeyValue {
        /// The part.
        part: String,
        /// The whole spec.
        spec: String,
    },
    /// A key given twice (which of the two was meant?).
    #[error("`{key}` is given twice in `{spec}`")]
    GivenTwice {
        /// The key.
        key: String,
        /// The whole spec.
        spec: String,
    },
}

/// A spec's name and its `(KEY, VALUE)` options, in the order given.
pub type Parts<'a> = (&'a str, Vec<(&'a str, &'a str)>);

/// Splits `text`, written `NAME[:KEY=VALUE]...`, into its name and its options,
/// trimmed, in the order given; no key may be given twice.
pub fn split(text: &str) -> Result<Parts<'_>, SpecError> {
    let mut parts = text.split(':');
    let name = parts.next().unwrap_or_default().trim();
    let options = key_values(parts, text)?;
    Ok((name, options))
}

/// The `KEY=VALUE` pairs of `parts`, trimmed, each key once; `spec` is the text they
/// come from, for messages.
pub fn key_values<'a>(
    parts: impl Iterator<Item = &'a str>,
    spec: &str,
) -> Result<Vec<(&'a str, &'a str)>, SpecError> {
    let mut options: Vec<(&str, &str)> = Vec::new();
    for part in parts {
        let (key, value) = part
            .split_once('=')
            .map(|(key, value)| (key.trim(), value.trim()))
            .ok_or_else(|| SpecError::NotKeyValue {
                part: part.to_owned(),
                spec: spec.to_owned(),
            })?;
        if options.iter().any(|(k, _)| *k == key) {
            return Err(SpecError::GivenTwice {
                key: key.to_owned(),
                spec: spec.to_owned(),
            });
        }
        options.push((key, value));
    }
    Ok(options)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_spec_splits_into_its_name_and_trimmed_options_in_order() {
        assert_eq!(
            split("texture: filter = linear :anisotropy=16"),
            Ok(("texture", vec![("filter", "linear"), ("anisotropy", "16")]))
        );
        assert_eq!(split("fragment"), Ok(("fragment", vec![])));
    }

    #[test]
    fn a_part_without_an_equals_sign_is_refused_by_name() {
        let error = split("fragment:layers").unwrap_err();
        assert_eq!(
            error.to_string(),
            "`layers` in `fragment:layers` is not KEY=VALUE"
        );
    }

    #[test]
    fn a_key_given_twice_is_refused_by_name() {
        let error = split("fragment:lights=2:lights=3").unwrap_err();
        assert_eq!(
            error.to_string(),
            "`lights` is given twice in `fragment:lights=2:lights=3`"
        );
    }
}
