//! GeoTIFF height maps (docs/model.md#measured-surfaces): the first image's single band of
//! heights in metres, its pixel size from the model-pixel-scale tag (33550), and missing
//! pixels from the GDAL no-data tag (42113) or NaN.

use std::io::Cursor;
use std::path::Path;

use tiff::ColorType;
use tiff::decoder::{Decoder, DecodingResult, Limits};
use tiff::tags::Tag;

use super::format::HeightGrid;
use crate::error::{Error, Result};
use crate::surface::io::MAX_IMPORT_CELLS;

/// Largest relative difference between a pixel's two sides for it to count as square.
const SQUARE_PIXEL_TOLERANCE: f64 = 1e-6;

fn tiff_error(path: &Path, e: tiff::TiffError) -> Error {
    Error::file(path, format!("not a readable GeoTIFF: {e}"))
}

/// Read a GeoTIFF's heights; `pixel_m` overrides its pixel size (and is required when the file
/// has no pixel-scale tag or non-square pixels).
pub fn parse_geotiff(bytes: &[u8], path: &Path, pixel_m: Option<f64>) -> Result<HeightGrid> {
    let mut limits = Limits::default();
    limits.decoding_buffer_size = MAX_IMPORT_CELLS * 8;
    let mut decoder = Decoder::new(Cursor::new(bytes))
        .map_err(|e| tiff_error(path, e))?
        .with_limits(limits);
    let (width, height) = decoder.dimensions().map_err(|e| tiff_error(path, e))?;
    let (cols, rows) = (width as usize, height as usize);
    match decoder.colortype().map_err(|e| tiff_error(path, e))? {
        ColorType::Gray(_) | ColorType::Multiband { num_samples: 1, .. } => {}
        other => {
            return Err(Error::file(
                path,
                format!(
                    "no height band: the image holds {other:?} pixels; a height map has one \
                     sample per pixel (a single grey or data band of heights in m)"
                ),
            ));
        }
    }
    if rows.saturating_mul(cols) > MAX_IMPORT_CELLS {
        return Err(Error::file(
            path,
            format!("{rows} x {cols} pixels, more than the {MAX_IMPORT_CELLS} accepted"),
        ));
    }
    let spacing_m = match pixel_m {
        Some(p) => p,
        None => tagged_pixel_m(&mut decoder, path)?,
    };
    let no_data = match decoder
        .find_tag(Tag::GdalNodata)
        .map_err(|e| tiff_error(path, e))?
    {
        Some(value) => {
            let text = value.into_string().map_err(|e| tiff_error(path, e))?;
            let text = text.trim_matches(char::from(0)).trim();
            Some(text.parse::<f64>().map_err(|_| {
                Error::file(
                    path,
                    format!("the GDAL no-data tag (42113) '{text}' is not a number"),
                )
            })?)
        }
        None => None,
    };
    let image = decoder.read_image().map_err(|e| tiff_error(path, e))?;
    let mut heights_m = as_f64(image);
    if heights_m.len() != rows * cols {
        return Err(Error::file(
            path,
            format!(
                "no height band: {} samples decoded for {rows} x {cols} pixels",
                heights_m.len()
            ),
        ));
    }
    for h in &mut heights_m {
        if !h.is_finite() || no_data.is_some_and(|n| *h == n) {
            *h = f64::NAN;
        }
    }
    Ok(HeightGrid {
        rows,
        cols,
        spacing_m,
        heights_m,
    })
}

/// The pixel size of the model-pixel-scale tag: square pixels only.
fn tagged_pixel_m(decoder: &mut Decoder<Cursor<&[u8]>>, path: &Path) -> Result<f64> {
    let scale = decoder
        .find_tag(Tag::ModelPixelScaleTag)
        .map_err(|e| tiff_error(path, e))?
        .map(|v| v.into_f64_vec())
        .transpose()
        .map_err(|e| tiff_error(path, e))?;
    let Some(scale) = scale else {
        return Err(Error::file(
            path,
            "no model-pixel-scale tag (33550) gives the pixel size: give it with --spacing-mm \
             (or surface.imported_pixel_m)",
        ));
    };
    match scale[..] {
        [sx, sy, ..] if sx > 0.0 && sy > 0.0 && sx.is_finite() && sy.is_finite() => {
            if (sx - sy).abs() > SQUARE_PIXEL_TOLERANCE * sx {
                return Err(Error::file(
                    path,
                    format!(
                        "non-square pixels ({} x {} mm, model-pixel-scale tag 33550): the contact \
                         grid is square; resample the map, or give the pixel size with \
                         --spacing-mm if the tag is wrong",
                        sx * 1e3,
                        sy * 1e3
                    ),
                ));
            }
            Ok(sx)
        }
        _ => Err(Error::file(
            path,
            format!("the model-pixel-scale tag (33550) {scale:?} holds no positive pixel size"),
        )),
    }
}

fn as_f64(image: DecodingResult) -> Vec<f64> {
    fn all<T: Copy + Into<f64>>(v: Vec<T>) -> Vec<f64> {
        v.into_iter().map(Into::into).collect()
    }
    match image {
        DecodingResult::U8(v) => all(v),
        DecodingResult::U16(v) => all(v),
        DecodingResult::U32(v) => all(v),
        DecodingResult::U64(v) => v.into_iter().map(|x| x as f64).collect(),
        DecodingResult::F16(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::F32(v) => all(v),
        DecodingResult::F64(v) => v,
        DecodingResult::I8(v) => all(v),
        DecodingResult::I16(v) => all(v),
        DecodingResult::I32(v) => all(v),
        DecodingResult::I64(v) => v.into_iter().map(|x| x as f64).collect(),
    }
}
