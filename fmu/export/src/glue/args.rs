//! Checks of the C arguments: arrays and pointers.

use super::fail::{Fail, GlueError};
use super::version::Version;

/// A slice from a C array; NULL is an error unless `n` is 0.
///
/// # Safety
/// A non-NULL `p` points to `n` values that live for `'a`.
pub unsafe fn slice<'a, V: Version, T>(
    p: *const T,
    n: usize,
    what: &'static str,
) -> Result<&'a [T], Fail> {
    if n == 0 {
        Ok(&[])
    } else if p.is_null() {
        Err(null_array::<V>(what, n))
    } else {
        // SAFETY: the master passes arrays of length n.
        Ok(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

/// A mutable slice from a C array; NULL is an error unless `n` is 0.
///
/// # Safety
/// A non-NULL `p` points to `n` writable values that live for `'a`, aliased by nothing else.
pub unsafe fn slice_mut<'a, V: Version, T>(
    p: *mut T,
    n: usize,
    what: &'static str,
) -> Result<&'a mut [T], Fail> {
    if n == 0 {
        Ok(&mut [])
    } else if p.is_null() {
        Err(null_array::<V>(what, n))
    } else {
        // SAFETY: the master passes arrays of length n.
        Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

fn null_array<V: Version>(what: &'static str, n: usize) -> Fail {
    GlueError::NullArray {
        what,
        count: V::COUNT,
        n,
    }
    .into()
}

/// An error if `p` is NULL.
pub fn non_null<T>(p: *const T, what: &'static str) -> Result<(), Fail> {
    if p.is_null() {
        Err(GlueError::Null(what).into())
    } else {
        Ok(())
    }
}
