//! The `NAME[:KEY=VALUE]...` form in which a benchmark scene (`bench -b`) and a
//! material of `shadelab brdf` are written on the command line: one parser for both.

/// A part of a spec that is not `KEY=VALUE`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("`{part}` in `{spec}` is not KEY=VALUE")]
pub struct SpecError {
    /// The part.
    pub part: String,
    /// The whole spec.
    pub spec: String,
}

/// A spec's name and its `(KEY, VALUE)` options, in the order given.
pub type Parts<'a> = (&'a str, Vec<(&'a str, &'a str)>);

/// Splits `text`, written `NAME[:KEY=VALUE]...`, into its name and its options,
/// trimmed, in the order given.
pub fn split(text: &str) -> Result<Parts<'_>, SpecError> {
    let mut parts = text.split(':');
    let name = parts.next().unwrap_or_default().trim();
    let options = parts
        .map(|part| {
            part.split_once('=')
                .map(|(key, value)| (key.trim(), value.trim()))
                .ok_or_else(|| SpecError {
                    part: part.to_owned(),
                    spec: text.to_owned(),
                })
        })
        .collect::<Result<_, _>>()?;
    Ok((name, options))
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
}
