//! Which frames a render makes and where each goes: `--frames A..B`,
//! `--frame F` and `--time T` against the scene's clock, and output names
//! whose run of `#` receives the zero-padded frame number.

use crate::animation::Clock;
use std::path::{Path, PathBuf};

/// What to render: frames of the clock, or one picture at a time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Plan {
    /// Frames `first` to `last`, both included.
    Frames { first: u32, last: u32 },
    /// One picture of the scene at this time, in seconds.
    Time(f64),
}

impl Plan {
    /// The plan the options ask for; with none, the whole animation when the
    /// output name has a `#`, else frame 0.
    pub(super) fn choose(
        frames: Option<(u32, u32)>,
        frame: Option<u32>,
        time: Option<f64>,
        clock: Option<Clock>,
        numbered_output: bool,
    ) -> Result<Plan, String> {
        let plan = match (frames, frame, time) {
            (Some((first, last)), _, _) => Plan::Frames { first, last },
            (None, Some(f), _) => Plan::Frames { first: f, last: f },
            (None, None, Some(t)) => return Ok(Plan::Time(t)),
            (None, None, None) => match clock {
                Some(c) if numbered_output => Plan::Frames {
                    first: 0,
                    last: c.frames - 1,
                },
                _ => Plan::Frames { first: 0, last: 0 },
            },
        };
        if let Plan::Frames { first, last } = plan {
            let count = clock.map_or(1, |c| c.frames);
            for f in [first, last] {
                if f >= count {
                    return Err(match clock {
                        Some(_) => format!(
                            "frame {f} is outside the animation: its frames are 0 to {} \
                             (`animation.frames` is {count})",
                            count - 1
                        ),
                        None => format!(
                            "frame {f} is outside the scene: without `animation` it has \
                             frame 0 only (--time T renders it at any time)"
                        ),
                    });
                }
            }
        }
        Ok(plan)
    }

    /// How many pictures the plan makes.
    pub(super) fn count(&self) -> u64 {
        match self {
            Plan::Frames { first, last } => u64::from(last - first) + 1,
            Plan::Time(_) => 1,
        }
    }

    /// The frame numbers and their times.
    pub(super) fn pictures(&self, clock: Option<Clock>) -> Vec<(Option<u32>, f64)> {
        match *self {
            Plan::Frames { first, last } => (first..=last)
                .map(|f| (Some(f), clock.map_or(0.0, |c| c.time(f))))
                .collect(),
            Plan::Time(t) => vec![(None, t)],
        }
    }
}

/// `A..B` (both included, A ≤ B) or a single frame `F`.
pub(super) fn parse_frames(text: &str) -> Result<(u32, u32), String> {
    let shown = crate::text::for_terminal(text, 40);
    let number = |s: &str| -> Result<u32, String> {
        let s = s.trim();
        if s.is_empty() {
            return Err(format!(
                "`{shown}` is no frame range: a frame number is missing (is the environment \
                 variable it comes from set?); expected A..B, as 0..47"
            ));
        }
        s.parse::<u32>().map_err(|_| {
            format!("`{shown}` is no frame range: expected whole numbers A..B, as 0..47")
        })
    };
    let (first, last) = match text.split_once("..") {
        Some((a, b)) => (number(a)?, number(b.strip_prefix('=').unwrap_or(b))?),
        None => {
            let f = number(text)?;
            (f, f)
        }
    };
    if first > last {
        return Err(format!(
            "`{shown}` is no frame range: the first frame comes after the last"
        ));
    }
    Ok((first, last))
}

/// A time in seconds: any finite number.
pub(super) fn parse_time(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(t) if t.is_finite() => Ok(t),
        _ => Err(format!(
            "`{}` is no time: expected a number of seconds",
            crate::text::for_terminal(text, 40)
        )),
    }
}

/// Where the run of `#` that numbers frames sits in a file name: the last
/// run in the name itself (not in its folders).
fn hashes(path: &Path) -> Option<(usize, usize)> {
    let text = path.to_str()?;
    let name_start = text.len() - path.file_name()?.to_str()?.len();
    let end = text[name_start..].rfind('#')? + name_start + 1;
    let start = text[..end].trim_end_matches('#').len();
    Some((start, end))
}

/// Whether `path` has a `#` run for the frame number.
pub(super) fn is_numbered(path: &Path) -> bool {
    hashes(path).is_some()
}

/// The output of frame `frame`: the `#` run replaced by the number, padded
/// with zeros to the run's length (longer numbers are written whole).
pub(super) fn numbered(path: &Path, frame: u32) -> PathBuf {
    match hashes(path) {
        Some((start, end)) => {
            let text = path.to_str().expect("checked by hashes");
            let width = end - start;
            PathBuf::from(format!("{}{frame:0width$}{}", &text[..start], &text[end..]))
        }
        None => path.to_path_buf(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hashes_take_the_frame_number() {
        let p = Path::new("out/a#b/ball.####.png");
        assert_eq!(numbered(p, 7), Path::new("out/a#b/ball.0007.png"));
        assert_eq!(numbered(p, 123_456), Path::new("out/a#b/ball.123456.png"));
        assert_eq!(numbered(Path::new("f#.exr"), 3), Path::new("f3.exr"));
        assert!(!is_numbered(Path::new("x#/plain.png")));
    }

    #[test]
    fn frame_ranges_parse_and_refuse() {
        assert_eq!(parse_frames("0..47"), Ok((0, 47)));
        assert_eq!(parse_frames("5"), Ok((5, 5)));
        assert_eq!(parse_frames("3..=4"), Ok((3, 4)));
        assert!(parse_frames("4..3").unwrap_err().contains("comes after"));
        assert!(parse_frames("..3").unwrap_err().contains("missing"));
        assert!(parse_frames("a..b").is_err());
    }

    #[test]
    fn plans_stay_inside_the_clock() {
        let clock = Some(Clock {
            frames: 48,
            fps: 24.0,
        });
        assert_eq!(
            Plan::choose(None, None, None, clock, true),
            Ok(Plan::Frames { first: 0, last: 47 })
        );
        assert_eq!(
            Plan::choose(None, None, None, clock, false),
            Ok(Plan::Frames { first: 0, last: 0 })
        );
        assert!(
            Plan::choose(Some((40, 48)), None, None, clock, true)
                .unwrap_err()
                .contains("0 to 47")
        );
        assert!(Plan::choose(None, Some(1), None, None, false).is_err());
        assert_eq!(
            Plan::choose(None, None, Some(0.3), None, false),
            Ok(Plan::Time(0.3))
        );
        let plan = Plan::Frames { first: 2, last: 3 };
        assert_eq!(
            plan.pictures(clock),
            vec![(Some(2), 2.0 / 24.0), (Some(3), 3.0 / 24.0)]
        );
    }
}
