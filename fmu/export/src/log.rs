//! Log categories of both FMI versions (declared in modelDescription.xml, switched by
//! fmi2SetDebugLogging / fmi3SetDebugLogging) and an instance's settings of them.

use std::error::Error;
use std::ffi::{CStr, CString};

/// Log categories declared in modelDescription.xml (`logAll` switches on every other one).
pub const CATEGORIES: [(&str, &str); 6] = [
    ("logEvents", "Calls of the FMI functions and mode changes"),
    ("logStatusWarning", "Messages with status fmi2Warning"),
    ("logStatusDiscard", "Messages with status fmi2Discard"),
    (
        "logStatusError",
        "Messages with status fmi2Error (always logged)",
    ),
    (
        "logStatusFatal",
        "Messages with status fmi2Fatal (always logged)",
    ),
    ("logAll", "Every message"),
];

/// The names of [`CATEGORIES`], as the loggers get them.
pub const CATEGORY_NAMES: [&CStr; CATEGORIES.len()] = [
    c"logEvents",
    c"logStatusWarning",
    c"logStatusDiscard",
    c"logStatusError",
    c"logStatusFatal",
    c"logAll",
];

/// Index of `logAll` in [`CATEGORIES`].
const LOG_ALL: usize = CATEGORIES.len() - 1;

/// The category of a message (the index of its name in [`CATEGORIES`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Category {
    /// Calls of the FMI functions and mode changes.
    Events = 0,
    /// Warnings.
    StatusWarning = 1,
    /// Discarded steps and unavailable status.
    StatusDiscard = 2,
    /// Errors: always logged.
    StatusError = 3,
    /// Fatal errors (panics): always logged.
    StatusFatal = 4,
}

impl Category {
    /// The name the logger gets.
    pub fn name(self) -> &'static CStr {
        CATEGORY_NAMES[self as usize]
    }
}

/// A category name fmi2SetDebugLogging / fmi3SetDebugLogging does not know.
#[derive(Debug, thiserror::Error)]
#[error("unknown log category {0:?}")]
pub struct UnknownCategory(pub CString);

/// Whether an instance logs, and which categories.
#[derive(Clone, Copy, Debug)]
pub struct LogSettings {
    on: bool,
    categories: [bool; CATEGORIES.len()],
}

fn index_of(name: &CStr) -> Result<usize, UnknownCategory> {
    CATEGORY_NAMES
        .iter()
        .position(|c| *c == name)
        .ok_or_else(|| UnknownCategory(name.to_owned()))
}

impl LogSettings {
    /// Logging `on` or off, with every category.
    pub fn new(on: bool) -> Self {
        LogSettings {
            on,
            categories: [on; CATEGORIES.len()],
        }
    }

    /// Whether a message of this category would be passed to the logger.
    #[inline]
    pub fn wants(&self, category: Category) -> bool {
        match category {
            Category::StatusError | Category::StatusFatal => true,
            _ => self.on && (self.categories[category as usize] || self.categories[LOG_ALL]),
        }
    }

    /// FMI 3.0's order: checks every name, then switches logging and the named categories
    /// (`names` = None: every category); an unknown name changes nothing.
    pub fn set_all_or_none(
        &mut self,
        on: bool,
        names: Option<&[&CStr]>,
    ) -> Result<(), UnknownCategory> {
        let mut categories = self.categories;
        match names {
            None => categories = [on; CATEGORIES.len()],
            Some(names) => {
                for name in names {
                    categories[index_of(name)?] = on;
                }
            }
        }
        self.on = on;
        self.categories = categories;
        Ok(())
    }

    /// FMI 2.0's order: switches logging, then the named categories one by one (`names` =
    /// None: every category), stopping at the first unknown name.
    pub fn set_in_order(
        &mut self,
        on: bool,
        names: Option<&[&CStr]>,
    ) -> Result<(), UnknownCategory> {
        self.on = on;
        match names {
            None => self.categories = [on; CATEGORIES.len()],
            Some(names) => {
                for name in names {
                    self.categories[index_of(name)?] = on;
                }
            }
        }
        Ok(())
    }
}

/// `error: its source: the source's source ...`: the one line a log message gives an error.
pub fn chain(error: &(dyn Error + 'static)) -> String {
    let mut text = error.to_string();
    let mut source = error.source();
    while let Some(e) = source {
        text.push_str(": ");
        text.push_str(&e.to_string());
        source = e.source();
    }
    text
}
