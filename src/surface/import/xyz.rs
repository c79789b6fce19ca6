//! Scattered XYZ point clouds (docs/model.md#measured-surfaces): ASCII, one point a line, x y z
//! in metres separated by white space or commas (further columns ignored), an optional header
//! line, `#` comment lines.

use std::path::Path;

use crate::error::{Error, Result};

/// Fewest points accepted (and they must not lie on one line).
pub const MIN_POINTS: usize = 3;

/// One measured point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    /// x in m.
    pub x_m: f64,
    /// y in m.
    pub y_m: f64,
    /// Height z in m (upward).
    pub z_m: f64,
    /// File line (1-based).
    pub line: usize,
}

/// Parse a point cloud; errors name the file and line.
pub fn parse_xyz(bytes: &[u8], path: &Path) -> Result<Vec<Point>> {
    let text = std::str::from_utf8(bytes)
        .map_err(|e| Error::file(path, format!("not a text file: {e}")))?;
    let mut points = Vec::new();
    let mut header_seen = false;
    for (k, raw) in text.lines().enumerate() {
        let line = k + 1;
        let content = raw.trim();
        if content.is_empty() || content.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = content
            .split(|c: char| c == ',' || c.is_whitespace())
            .filter(|f| !f.is_empty())
            .collect();
        let numbers: Vec<Option<f64>> = fields.iter().take(3).map(|f| f.parse().ok()).collect();
        if points.is_empty() && !header_seen && numbers.iter().any(Option::is_none) {
            header_seen = true;
            continue;
        }
        points.push(point(path, line, &fields, &numbers)?);
    }
    check_points(path, &mut points)?;
    Ok(points)
}

fn point(path: &Path, line: usize, fields: &[&str], numbers: &[Option<f64>]) -> Result<Point> {
    if fields.len() < 3 {
        return Err(Error::file_at(
            path,
            line,
            None,
            format!("{} value(s); a point needs x y z", fields.len()),
        ));
    }
    let mut xyz = [0.0; 3];
    for (c, name) in ["x_m", "y_m", "z_m"].into_iter().enumerate() {
        xyz[c] = match numbers[c] {
            Some(v) if v.is_finite() => v,
            Some(_) => {
                return Err(Error::file_at(
                    path,
                    line,
                    Some(c + 1),
                    format!(
                        "{name}: '{}' is not finite; expected a finite number",
                        fields[c]
                    ),
                ));
            }
            None => {
                return Err(Error::file_at(
                    path,
                    line,
                    Some(c + 1),
                    format!(
                        "{name}: '{}' is not a number; expected a finite number",
                        fields[c]
                    ),
                ));
            }
        };
    }
    Ok(Point {
        x_m: xyz[0],
        y_m: xyz[1],
        z_m: xyz[2],
        line,
    })
}

/// Enough points, not on one line, and no position twice.
fn check_points(path: &Path, points: &mut [Point]) -> Result<()> {
    if points.len() < MIN_POINTS || on_one_line(points) {
        return Err(Error::file(
            path,
            format!(
                "too few points: {} point(s){}; a surface needs at least {MIN_POINTS} not on one \
                 line",
                points.len(),
                if points.len() >= MIN_POINTS {
                    ", all on one line"
                } else {
                    ""
                }
            ),
        ));
    }
    points.sort_by(|a, b| a.x_m.total_cmp(&b.x_m).then(a.y_m.total_cmp(&b.y_m)));
    if let Some(w) = points
        .windows(2)
        .find(|w| w[0].x_m == w[1].x_m && w[0].y_m == w[1].y_m)
    {
        let (first, second) = if w[0].line < w[1].line {
            (w[0], w[1])
        } else {
            (w[1], w[0])
        };
        return Err(Error::file_at(
            path,
            second.line,
            None,
            format!(
                "duplicate point: (x, y) = ({}, {}) m is also on line {} (z = {} and {} m); a \
                 surface has one height per position",
                second.x_m, second.y_m, first.line, first.z_m, second.z_m
            ),
        ));
    }
    Ok(())
}

/// Whether every point lies on the line through the first two distinct ones.
fn on_one_line(points: &[Point]) -> bool {
    let a = points[0];
    let Some(b) = points.iter().find(|p| p.x_m != a.x_m || p.y_m != a.y_m) else {
        return true;
    };
    let (dx, dy) = (b.x_m - a.x_m, b.y_m - a.y_m);
    let scale = dx.hypot(dy);
    points
        .iter()
        .all(|p| ((p.x_m - a.x_m) * dy - (p.y_m - a.y_m) * dx).abs() <= 1e-12 * scale * scale)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn error(text: &str) -> String {
        parse_xyz(text.as_bytes(), Path::new("p.xyz"))
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn headers_separators_and_extra_columns_are_read() {
        let text = "# laser scan\nx,y,z,intensity\n0,0,1e-3,7\n1.0 0 2e-3\n0\t1\t3e-3 9 9\n";
        let points = parse_xyz(text.as_bytes(), Path::new("p.xyz")).unwrap();
        assert_eq!(points.len(), 3);
        assert!(points.iter().any(|p| p.z_m == 3e-3 && p.line == 5));
    }

    #[test]
    fn bad_clouds_get_clear_errors() {
        let e = error("0 0 0\n1 0 nan\n0 1 0\n");
        assert_eq!(
            e,
            "p.xyz:2:3: z_m: 'nan' is not finite; expected a finite number"
        );
        let e = error("0 0 0\n1 0 1\n0 1 2\n1 0 3\n");
        assert!(
            e.starts_with("p.xyz:4: duplicate point: (x, y) = (1, 0) m is also on line 2"),
            "{e}"
        );
        assert!(error("0 0 0\n1 1 1\n").contains("too few points: 2 point(s)"));
        assert!(error("0 0 0\n1 1 1\n2 2 0\n").contains("all on one line"));
        assert_eq!(
            error("0 0 0\n1 x 1\n"),
            "p.xyz:2:2: y_m: 'x' is not a number; expected a finite number"
        );
        assert!(error("x y z\n").contains("0 point(s)"));
    }
}
