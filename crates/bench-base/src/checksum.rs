//! Sealed JSON files: a CRC-32 of the file's content, stored in the file, so a flipped bit is refused rather than loaded.
//!
//! A sealed file is a JSON object whose first member is `"checksum":"crc32:<8 lowercase hex digits>"`,
//! written exactly so (no spaces) right after the opening brace and followed by a comma.
//! The digits are the CRC-32 (IEEE 802.3, the checksum of zlib and PNG) of the file's bytes with that member and its comma removed,
//! and without the final newline: for `{"checksum":"crc32:…",REST` it is the CRC-32 of `{REST`.
//! Writing is therefore: serialize the object compactly, compute the CRC-32, insert the member; reading is the reverse,
//! on the bytes as they are, so the check needs no canonical form of the JSON.
//! Any JSON file format can adopt the scheme; the CRC-32 detects every single-bit error and every burst of up to 32 bits.

use std::fmt;

/// What comes before the digits in a sealed file.
const PREFIX: &str = "{\"checksum\":\"crc32:";

/// Why a file's seal does not hold.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SealError {
    /// The file does not begin with a checksum member.
    Missing,
    /// The stored checksum is not the content's.
    Mismatch {
        /// The checksum stored in the file.
        stored: String,
        /// The checksum of the content as read.
        computed: String,
    },
}

impl std::error::Error for SealError {}

impl fmt::Display for SealError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Missing => write!(f, "it has no checksum (it must begin with {PREFIX}…)"),
            Self::Mismatch { stored, computed } => write!(
                f,
                "checksum mismatch: the file says crc32:{stored}, its content is crc32:{computed}; the file is corrupt or truncated, or was edited"
            ),
        }
    }
}

/// The CRC-32 of `bytes` as 8 lowercase hex digits.
pub fn crc32_hex(bytes: &[u8]) -> String {
    format!("{:08x}", crc32fast::hash(bytes))
}

/// Seals a compact JSON object (`{…}`): inserts the checksum member first and appends a final newline.
///
/// Anything that is not an object is returned with only the newline added (there is nowhere to put the member).
pub fn seal(object: &str) -> String {
    let Some(rest) = object.strip_prefix('{') else {
        return format!("{object}\n");
    };
    let sum = crc32_hex(object.as_bytes());
    let comma = if rest.starts_with('}') { "" } else { "," };
    format!("{PREFIX}{sum}\"{comma}{rest}\n")
}

/// Checks a sealed file's checksum and returns its content without the checksum member (the object that was sealed).
///
/// # Errors
/// [`SealError::Missing`] if the file does not begin with the member, [`SealError::Mismatch`] if the content changed.
pub fn unseal(text: &str) -> Result<String, SealError> {
    let Some(after) = text.strip_prefix(PREFIX) else {
        return Err(SealError::Missing);
    };
    let (stored, tail) = match (after.get(..8), after.get(8..)) {
        (Some(d), Some(t)) if d.bytes().all(|b| b.is_ascii_hexdigit()) => (d, t),
        _ => return Err(SealError::Missing),
    };
    let rest = tail
        .strip_prefix("\",")
        .or_else(|| tail.strip_prefix('"').filter(|t| t.starts_with('}')))
        .ok_or(SealError::Missing)?;
    let rest = rest.strip_suffix('\n').unwrap_or(rest);
    let object = format!("{{{rest}");
    let computed = crc32_hex(object.as_bytes());
    if computed == stored {
        Ok(object)
    } else {
        Err(SealError::Mismatch {
            stored: stored.to_string(),
            computed,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seal_and_unseal_round_trip() {
        for object in [r#"{"a":1,"b":[2.5,"x"]}"#, "{}"] {
            let sealed = seal(object);
            assert!(
                sealed.starts_with(PREFIX) && sealed.ends_with('\n'),
                "{sealed}"
            );
            let value: serde_json::Value = serde_json::from_str(&sealed).unwrap();
            assert!(value["checksum"].as_str().unwrap().starts_with("crc32:"));
            assert_eq!(unseal(&sealed).unwrap(), object);
        }
        // The CRC-32 of IEEE 802.3 (check value of "123456789").
        assert_eq!(crc32_hex(b"123456789"), "cbf43926");
    }

    #[test]
    fn every_single_bit_flip_is_refused() {
        let sealed = seal(r#"{"format":"x","done":150,"arm":{"theta":0.123456789,"omega":-1e-7}}"#);
        let bytes = sealed.as_bytes();
        for i in 0..bytes.len() {
            for bit in 0..8 {
                let mut b = bytes.to_vec();
                b[i] ^= 1 << bit;
                let text = String::from_utf8_lossy(&b);
                assert!(
                    unseal(&text).is_err(),
                    "flip of bit {bit} of byte {i} accepted"
                );
            }
        }
        assert_eq!(unseal(r#"{"format":"x"}"#), Err(SealError::Missing));
    }
}
