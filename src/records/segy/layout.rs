//! The byte layout of a SEG-Y file (SEG-Y rev 1, 2002, and rev 2.0, 2017): the file headers,
//! the trace headers, the byte order and the sample formats this reader decodes.
//!
//! Byte positions are the standard's 1-based ones in the names and messages, 0-based offsets in
//! the code.

/// Length of the textual file header, in bytes.
pub const TEXT_HEADER_BYTES: usize = 3200;
/// Length of the binary file header, in bytes.
pub const BINARY_HEADER_BYTES: usize = 400;
/// Length of a trace header, in bytes.
pub const TRACE_HEADER_BYTES: usize = 240;
/// The rev 2 byte-order constant (binary header bytes 3297-3300), as the writer's order reads it.
pub const BYTE_ORDER_CONSTANT: u32 = 0x0102_0304;

/// A header field: where it sits and how it is named in messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Field {
    /// 0-based offset in its header.
    pub offset: usize,
    /// Length in bytes (2 or 4).
    pub bytes: usize,
    /// "samples per data trace (binary header bytes 3221-3222)".
    pub name: &'static str,
}

/// Binary header: sample interval in µs.
pub const SAMPLE_INTERVAL: Field = Field {
    offset: 16,
    bytes: 2,
    name: "sample interval (binary header bytes 3217-3218)",
};
/// Binary header: samples per data trace.
pub const SAMPLES_PER_TRACE: Field = Field {
    offset: 20,
    bytes: 2,
    name: "samples per data trace (binary header bytes 3221-3222)",
};
/// Binary header: data sample format code.
pub const FORMAT_CODE: Field = Field {
    offset: 24,
    bytes: 2,
    name: "data sample format code (binary header bytes 3225-3226)",
};
/// Binary header: the rev 2 byte-order constant.
pub const BYTE_ORDER: Field = Field {
    offset: 96,
    bytes: 4,
    name: "byte-order constant (binary header bytes 3297-3300)",
};
/// Binary header: fixed-length trace flag (1: every trace has the binary header's length).
pub const FIXED_LENGTH: Field = Field {
    offset: 302,
    bytes: 2,
    name: "fixed length trace flag (binary header bytes 3503-3504)",
};
/// Binary header: number of extended textual headers after the binary header.
pub const EXTENDED_HEADERS: Field = Field {
    offset: 304,
    bytes: 2,
    name: "number of extended textual headers (binary header bytes 3505-3506)",
};
/// Binary header: rev 2 count of additional 240-byte trace headers.
pub const ADDITIONAL_TRACE_HEADERS: Field = Field {
    offset: 306,
    bytes: 4,
    name: "additional trace headers (binary header bytes 3507-3510)",
};
/// Trace header: field record number (original field record, FFID).
pub const FIELD_RECORD: Field = Field {
    offset: 8,
    bytes: 4,
    name: "field record number (trace header bytes 9-12)",
};
/// Trace header: trace number within the original field record (the recorder's channel).
pub const CHANNEL: Field = Field {
    offset: 12,
    bytes: 4,
    name: "trace number within the field record (trace header bytes 13-16)",
};
/// Trace header: trace identification code.
pub const TRACE_ID: Field = Field {
    offset: 28,
    bytes: 2,
    name: "trace identification code (trace header bytes 29-30)",
};
/// Trace header: number of samples in this trace.
pub const TRACE_SAMPLES: Field = Field {
    offset: 114,
    bytes: 2,
    name: "number of samples in this trace (trace header bytes 115-116)",
};
/// Trace header: sample interval of this trace in µs.
pub const TRACE_INTERVAL: Field = Field {
    offset: 116,
    bytes: 2,
    name: "sample interval of this trace (trace header bytes 117-118)",
};

/// The byte order of a file's binary numbers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ByteOrder {
    /// Most significant byte first: the standard's order, and rev 1's only one.
    Big,
    /// Least significant byte first: allowed by rev 2, flagged by its byte-order constant.
    Little,
}

impl ByteOrder {
    /// The unsigned value of `field` in `header`.
    pub fn unsigned(self, header: &[u8], field: Field) -> u32 {
        let bytes = &header[field.offset..field.offset + field.bytes];
        let folded = |acc: u32, b: &u8| (acc << 8) | u32::from(*b);
        match self {
            ByteOrder::Big => bytes.iter().fold(0, folded),
            ByteOrder::Little => bytes.iter().rev().fold(0, folded),
        }
    }

    /// The signed (two's complement) value of `field` in `header`.
    pub fn signed(self, header: &[u8], field: Field) -> i32 {
        let value = self.unsigned(header, field);
        match field.bytes {
            2 => i32::from(value as u16 as i16),
            _ => value as i32,
        }
    }

    /// The byte order of a binary header: the rev 2 constant when it is set; otherwise the order
    /// in which the format code is one this reader knows (rev 1 files carry no constant), big
    /// endian when neither tells.
    pub fn of_binary_header(header: &[u8]) -> ByteOrder {
        for order in [ByteOrder::Big, ByteOrder::Little] {
            if order.unsigned(header, BYTE_ORDER) == BYTE_ORDER_CONSTANT {
                return order;
            }
        }
        let known = |order: ByteOrder| SampleFormat::of_code(order.unsigned(header, FORMAT_CODE));
        match (known(ByteOrder::Big), known(ByteOrder::Little)) {
            (None, Some(_)) => ByteOrder::Little,
            _ => ByteOrder::Big,
        }
    }
}

/// The data sample formats this reader decodes (binary header bytes 3225-3226).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SampleFormat {
    /// Code 1: 4-byte IBM hexadecimal floating point.
    IbmFloat32,
    /// Code 2: 4-byte two's complement integer.
    Int32,
    /// Code 3: 2-byte two's complement integer.
    Int16,
    /// Code 5: 4-byte IEEE floating point.
    IeeeFloat32,
    /// Code 6: 8-byte IEEE floating point (rev 2).
    IeeeFloat64,
    /// Code 8: 1-byte two's complement integer.
    Int8,
}

/// The format codes read, for messages.
pub const KNOWN_FORMATS: &str = "1 (IBM float), 2 (32-bit integer), 3 (16-bit integer), \
                                 5 (IEEE float), 6 (IEEE double) or 8 (8-bit integer)";

impl SampleFormat {
    /// The format of a code, if this reader decodes it.
    pub fn of_code(code: u32) -> Option<SampleFormat> {
        match code {
            1 => Some(SampleFormat::IbmFloat32),
            2 => Some(SampleFormat::Int32),
            3 => Some(SampleFormat::Int16),
            5 => Some(SampleFormat::IeeeFloat32),
            6 => Some(SampleFormat::IeeeFloat64),
            8 => Some(SampleFormat::Int8),
            _ => None,
        }
    }

    /// Bytes per sample.
    pub fn bytes(self) -> usize {
        match self {
            SampleFormat::Int8 => 1,
            SampleFormat::Int16 => 2,
            SampleFormat::IbmFloat32 | SampleFormat::Int32 | SampleFormat::IeeeFloat32 => 4,
            SampleFormat::IeeeFloat64 => 8,
        }
    }

    /// Decode one sample held in `bytes` (of length [`Self::bytes`]).
    pub fn decode(self, bytes: &[u8], order: ByteOrder) -> f64 {
        let mut word = [0u8; 8];
        let n = self.bytes();
        word[..n].copy_from_slice(&bytes[..n]);
        if order == ByteOrder::Little {
            word[..n].reverse();
        }
        // `word[..n]` now holds the sample most significant byte first.
        let be4 = [word[0], word[1], word[2], word[3]];
        match self {
            SampleFormat::IbmFloat32 => ibm_to_f64(u32::from_be_bytes(be4)),
            SampleFormat::Int32 => f64::from(i32::from_be_bytes(be4)),
            SampleFormat::Int16 => f64::from(i16::from_be_bytes([word[0], word[1]])),
            SampleFormat::IeeeFloat32 => f64::from(f32::from_be_bytes(be4)),
            SampleFormat::IeeeFloat64 => f64::from_be_bytes(word),
            SampleFormat::Int8 => f64::from(word[0] as i8),
        }
    }
}

/// An IBM System/360 single-precision float: sign bit, 7-bit base-16 exponent biased by 64,
/// 24-bit fraction; value = ±0.fraction × 16^(exponent − 64). Every such value is exact in an
/// f64. Written here rather than taken from a crate: the SEG-Y crates evaluated convert IBM
/// floats only in big-endian order, and rev 2 allows little-endian files.
pub fn ibm_to_f64(bits: u32) -> f64 {
    let sign = if bits >> 31 == 1 { -1.0 } else { 1.0 };
    let exponent = ((bits >> 24) & 0x7f) as i32 - 64;
    let fraction = f64::from(bits & 0x00ff_ffff) / f64::from(1u32 << 24);
    sign * fraction * 16f64.powi(exponent)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ibm_floats_decode_as_the_standard_defines_them() {
        // The standard's example: -118.625 = 0xC276A000.
        assert_eq!(ibm_to_f64(0xC276_A000), -118.625);
        assert_eq!(ibm_to_f64(0x4110_0000), 1.0);
        assert_eq!(ibm_to_f64(0), 0.0);
        // 0x3F100000: 1/16 × 16^-1 = 1/256.
        assert_eq!(ibm_to_f64(0x3F10_0000), 1.0 / 256.0);
    }

    #[test]
    fn samples_decode_in_both_byte_orders() {
        let be = 0xC276_A000u32.to_be_bytes();
        let le = 0xC276_A000u32.to_le_bytes();
        let ibm = SampleFormat::IbmFloat32;
        assert_eq!(ibm.decode(&be, ByteOrder::Big), -118.625);
        assert_eq!(ibm.decode(&le, ByteOrder::Little), -118.625);
        let int16 = SampleFormat::Int16;
        assert_eq!(
            int16.decode(&(-300i16).to_le_bytes(), ByteOrder::Little),
            -300.0
        );
        assert_eq!(
            int16.decode(&(-300i16).to_be_bytes(), ByteOrder::Big),
            -300.0
        );
        let double = SampleFormat::IeeeFloat64;
        assert_eq!(double.decode(&0.1f64.to_le_bytes(), ByteOrder::Little), 0.1);
    }
}
