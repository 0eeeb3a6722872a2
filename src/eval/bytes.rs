//! Little-endian byte encoding of the evaluation's hand-over formats ([`super::write_snapshot`],
//! [`super::TablePart::to_bytes`]): counts and indices as u32, numbers as f64 bits, text as a u32
//! byte length and UTF-8. Readers fail with the byte offset and what was being read.

use super::EvalError;

/// Appends values to a byte vector.
pub(super) struct Writer(pub(super) Vec<u8>);

impl Writer {
    pub(super) fn u32(&mut self, v: usize) {
        self.0.extend_from_slice(&(v as u32).to_le_bytes());
    }

    pub(super) fn f64(&mut self, v: f64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }

    pub(super) fn str(&mut self, s: &str) {
        self.u32(s.len());
        self.0.extend_from_slice(s.as_bytes());
    }

    pub(super) fn strings(&mut self, names: &[String]) {
        self.u32(names.len());
        names.iter().for_each(|n| self.str(n));
    }
}

/// A cursor over bytes of the format named by `what` (for error messages).
pub(super) struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
    what: &'static str,
}

impl<'a> Reader<'a> {
    /// Starts reading `bytes`, which must begin with `magic`.
    pub(super) fn new(
        bytes: &'a [u8],
        magic: &[u8],
        what: &'static str,
    ) -> Result<Reader<'a>, EvalError> {
        if !bytes.starts_with(magic) {
            return Err(EvalError::Data(format!(
                "{what}: these bytes are not one (no {} header)",
                String::from_utf8_lossy(magic)
            )));
        }
        Ok(Reader {
            bytes,
            at: magic.len(),
            what,
        })
    }

    pub(super) fn error(&self, problem: &str) -> EvalError {
        EvalError::Data(format!("{}, byte {}: {problem}", self.what, self.at))
    }

    /// Returns the number of bytes not read yet.
    pub(super) fn left(&self) -> usize {
        self.bytes.len() - self.at
    }

    pub(super) fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], EvalError> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.bytes.len());
        let end = end.ok_or_else(|| self.error(&format!("cut off in {what}")))?;
        let out = &self.bytes[self.at..end];
        self.at = end;
        Ok(out)
    }

    pub(super) fn u8(&mut self, what: &str) -> Result<u8, EvalError> {
        Ok(self.take(1, what)?[0])
    }

    pub(super) fn u32(&mut self, what: &str) -> Result<usize, EvalError> {
        let b = self.take(4, what)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize)
    }

    pub(super) fn f64(&mut self, what: &str) -> Result<f64, EvalError> {
        let mut a = [0; 8];
        a.copy_from_slice(self.take(8, what)?);
        Ok(f64::from_le_bytes(a))
    }

    /// Reads a count of items of at least `min_bytes` each, checked against the bytes left.
    pub(super) fn count(&mut self, what: &str, min_bytes: usize) -> Result<usize, EvalError> {
        let n = self.u32(what)?;
        if n.saturating_mul(min_bytes.max(1)) > self.left() {
            return Err(self.error(&format!("{n} of {what} cannot fit the bytes left")));
        }
        Ok(n)
    }

    pub(super) fn string(&mut self, what: &str) -> Result<String, EvalError> {
        let n = self.u32(what)?;
        let b = self.take(n, what)?.to_vec();
        String::from_utf8(b).map_err(|_| self.error(&format!("{what} is not UTF-8")))
    }

    pub(super) fn strings(&mut self, what: &str) -> Result<Vec<String>, EvalError> {
        let n = self.count(what, 4)?;
        (0..n).map(|_| self.string(what)).collect()
    }

    /// Fails unless every byte was read.
    pub(super) fn finish(&self) -> Result<(), EvalError> {
        match self.left() {
            0 => Ok(()),
            n => Err(self.error(&format!("{n} bytes follow the end"))),
        }
    }
}
