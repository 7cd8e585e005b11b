//! A foreign error printed once. Several parsers the plant uses (quick-xml, the `fmi` crate's
//! hard-xml) put their cause's text into their own message *and* return that cause as
//! `source()`, so the one `error:` line (`crate::error::chain`) would say it twice or more.
//! [`Flat`] keeps the error, prints its chain with each repeated text left out, and has no
//! source of its own.

use std::error::Error;
use std::fmt;

/// `E` with its chain of causes as one message, each text once.
#[derive(Debug)]
pub struct Flat<E>(pub E);

impl<E: Error> fmt::Display for Flat<E> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut out = self.0.to_string();
        let mut cause = self.0.source();
        while let Some(c) = cause {
            let text = c.to_string();
            if !text.is_empty() && !out.contains(&text) {
                out.push_str(": ");
                out.push_str(&text);
            }
            cause = c.source();
        }
        f.write_str(&out)
    }
}

impl<E: Error> Error for Flat<E> {}

#[cfg(test)]
mod tests {
    use super::Flat;

    #[derive(Debug, thiserror::Error)]
    #[error("syntax error: {0}")]
    struct Repeats(#[source] std::io::Error);

    #[test]
    fn says_each_text_once() {
        let e = Flat(Repeats(std::io::Error::other("tag not closed")));
        assert_eq!(e.to_string(), "syntax error: tag not closed");
        assert!(std::error::Error::source(&e).is_none());
    }
}
