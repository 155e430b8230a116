//! The first flat layer of an OpenEXR file with all its channels, as the
//! heightfield, texture and merge readers read it (each checks the header's
//! sizes against its own limits first).

use exr::image::{AnyChannels, FlatSamples, Image, Layer};
use exr::prelude::{ReadChannels, ReadLayers};
use std::io::Cursor;

/// A picture of one layer of any channels, each a flat list of samples.
pub type FlatPicture = Image<Layer<AnyChannels<FlatSamples>>>;

/// The first valid flat layer of the file `bytes` at its largest
/// resolution; `pedantic` also refuses what the exr crate would otherwise
/// pass over (for files that must be exactly what strahl wrote).
pub fn first_flat_layer(bytes: &[u8], pedantic: bool) -> Result<FlatPicture, exr::error::Error> {
    let reader = exr::prelude::read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes();
    if pedantic {
        reader.pedantic().from_buffered(Cursor::new(bytes))
    } else {
        reader.from_buffered(Cursor::new(bytes))
    }
}
