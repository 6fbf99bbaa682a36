//! A line-counting cursor over a universal file's bytes, and the data-set delimiter.

/// A cursor over the file's bytes that counts lines.
pub(super) struct Cursor<'a> {
    bytes: &'a [u8],
    pos: usize,
    /// 1-based number of the line at `pos`.
    pub(super) line: usize,
}

impl<'a> Cursor<'a> {
    /// A cursor at the start of `bytes` (line 1).
    pub(super) fn new(bytes: &'a [u8]) -> Self {
        Cursor {
            bytes,
            pos: 0,
            line: 1,
        }
    }

    /// The next line (without its `\n` or `\r\n`) and its number, or `None` at the end.
    pub(super) fn next_line(&mut self) -> Option<(&'a [u8], usize)> {
        if self.pos >= self.bytes.len() {
            return None;
        }
        let rest = &self.bytes[self.pos..];
        let (len, adv) = match rest.iter().position(|&b| b == b'\n') {
            Some(k) => (k, k + 1),
            None => (rest.len(), rest.len()),
        };
        let mut l = &rest[..len];
        if l.last() == Some(&b'\r') {
            l = &l[..l.len() - 1];
        }
        self.pos += adv;
        let n = self.line;
        self.line += 1;
        Some((l, n))
    }

    /// Take `n` bytes (binary data), counting the newlines inside them.
    pub(super) fn take(&mut self, n: usize) -> Option<&'a [u8]> {
        let end = self.pos.checked_add(n)?;
        let b = self.bytes.get(self.pos..end)?;
        self.line += b.iter().filter(|&&c| c == b'\n').count();
        self.pos = end;
        Some(b)
    }

    /// The number of bytes not read yet.
    pub(super) fn remaining(&self) -> usize {
        self.bytes.len() - self.pos
    }
}

/// A line holding `-1` (columns 1–6, blanks around it allowed): a data set's first or last.
pub(super) fn is_delimiter(l: &[u8]) -> bool {
    String::from_utf8_lossy(l).trim() == "-1"
}
