//! One line of output, formatted without `core::fmt` (which would link panic paths).

/// Longest line the firmware prints, bytes.
const CAPACITY: usize = 160;

/// A line being written; bytes past the capacity are dropped (no line comes close).
pub struct Line {
    buf: [u8; CAPACITY],
    len: usize,
}

impl Default for Line {
    fn default() -> Self {
        Self::new()
    }
}

impl Line {
    /// An empty line.
    pub fn new() -> Self {
        Line {
            buf: [0; CAPACITY],
            len: 0,
        }
    }

    fn byte(&mut self, b: u8) -> &mut Self {
        if let Some(slot) = self.buf.get_mut(self.len) {
            *slot = b;
            self.len += 1;
        }
        self
    }

    /// `s` as it is.
    pub fn text(&mut self, s: &[u8]) -> &mut Self {
        for b in s {
            self.byte(*b);
        }
        self
    }

    /// `n` in decimal.
    pub fn dec(&mut self, n: u32) -> &mut Self {
        let mut digits = [0u8; 10];
        let mut count = 0;
        let mut rest = n;
        for d in digits.iter_mut() {
            *d = b'0' + (rest % 10) as u8;
            rest /= 10;
            count += 1;
            if rest == 0 {
                break;
            }
        }
        for d in digits.iter().take(count).rev() {
            self.byte(*d);
        }
        self
    }

    /// `w` as 16 hex digits.
    pub fn hex(&mut self, w: u64) -> &mut Self {
        for shift in (0..16).rev() {
            let nibble = ((w >> (4 * shift)) & 0xf) as u8;
            self.byte(if nibble < 10 {
                b'0' + nibble
            } else {
                b'a' + nibble - 10
            });
        }
        self
    }

    /// The line with its newline.
    pub fn end(&mut self) -> &[u8] {
        self.byte(b'\n');
        self.buf.get(..self.len).unwrap_or(&self.buf)
    }
}
