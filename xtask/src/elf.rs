//! Just enough of a 32-bit little-endian ELF reader for the size report: section sizes and
//! the symbol table.

use std::path::Path;

/// A linked firmware image: its sections and symbols.
#[derive(Debug)]
pub struct Elf {
    /// (name, size) of every section.
    pub sections: Vec<(String, u64)>,
    /// Every symbol of `.symtab`.
    pub symbols: Vec<Symbol>,
}

/// One symbol table entry.
#[derive(Debug, Clone)]
pub struct Symbol {
    /// Name, as linked (mangled where Rust mangles it).
    pub name: String,
    /// Value (an address; bit 0 set for Thumb functions).
    pub value: u64,
    /// Size in bytes.
    pub size: u64,
}

impl Elf {
    /// Read and parse `path`.
    pub fn read(path: &Path) -> Result<Elf, String> {
        let data = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
        Elf::parse(&data)
            .map_err(|e| format!("{}: not a 32-bit little-endian ELF ({e})", path.display()))
    }

    fn parse(d: &[u8]) -> Result<Elf, &'static str> {
        if d.get(..4) != Some(b"\x7fELF".as_slice()) || d.get(4) != Some(&1) || d.get(5) != Some(&1)
        {
            return Err("bad magic or class");
        }
        let shoff = u32_at(d, 0x20)? as usize;
        let shentsize = u16_at(d, 0x2e)? as usize;
        let shnum = u16_at(d, 0x30)? as usize;
        let shstrndx = u16_at(d, 0x32)? as usize;
        let header = |i: usize| -> Result<SectionHeader, &'static str> {
            let at = shoff + i * shentsize;
            Ok(SectionHeader {
                name: u32_at(d, at)? as usize,
                kind: u32_at(d, at + 4)?,
                offset: u32_at(d, at + 16)? as usize,
                size: u32_at(d, at + 20)? as usize,
                link: u32_at(d, at + 24)? as usize,
                entsize: u32_at(d, at + 36)? as usize,
            })
        };
        let headers = (0..shnum).map(header).collect::<Result<Vec<_>, _>>()?;
        let names = headers.get(shstrndx).ok_or("no section names")?;
        let mut sections = Vec::new();
        let mut symbols = Vec::new();
        for h in &headers {
            sections.push((c_str(d, names.offset + h.name)?, h.size as u64));
            const SYMTAB: u32 = 2;
            if h.kind == SYMTAB {
                let strtab = headers.get(h.link).ok_or("symbol table without strings")?;
                let entsize = if h.entsize == 0 { 16 } else { h.entsize };
                for i in 0..h.size / entsize {
                    let at = h.offset + i * entsize;
                    symbols.push(Symbol {
                        name: c_str(d, strtab.offset + u32_at(d, at)? as usize)?,
                        value: u64::from(u32_at(d, at + 4)?),
                        size: u64::from(u32_at(d, at + 8)?),
                    });
                }
            }
        }
        Ok(Elf { sections, symbols })
    }

    /// Size of the section `name` (0 if absent).
    pub fn section(&self, name: &str) -> u64 {
        self.sections
            .iter()
            .filter(|(n, _)| n == name)
            .map(|(_, s)| s)
            .sum()
    }

    /// The address of the symbol `name` with the Thumb bit cleared.
    pub fn address(&self, name: &str) -> Option<u64> {
        self.symbols
            .iter()
            .find(|s| s.name == name)
            .map(|s| s.value & !1)
    }

    /// Whether a symbol named exactly `name` is linked.
    pub fn has(&self, name: &str) -> bool {
        self.symbols.iter().any(|s| s.name == name)
    }
}

struct SectionHeader {
    name: usize,
    kind: u32,
    offset: usize,
    size: usize,
    link: usize,
    entsize: usize,
}

fn u32_at(d: &[u8], at: usize) -> Result<u32, &'static str> {
    let b = d.get(at..at + 4).ok_or("truncated")?;
    Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
}

fn u16_at(d: &[u8], at: usize) -> Result<u16, &'static str> {
    let b = d.get(at..at + 2).ok_or("truncated")?;
    Ok(u16::from_le_bytes([b[0], b[1]]))
}

fn c_str(d: &[u8], at: usize) -> Result<String, &'static str> {
    let rest = d.get(at..).ok_or("string out of range")?;
    let end = rest
        .iter()
        .position(|b| *b == 0)
        .ok_or("unterminated string")?;
    Ok(String::from_utf8_lossy(&rest[..end]).into_owned())
}
