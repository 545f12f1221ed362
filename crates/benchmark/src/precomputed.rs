//! Maps computed elsewhere, scored like a method's: the file
//! `DIR/PAIR.map` (for example `0002.isometry.3.map`) is the map of the
//! pair `PAIR`, in any format of [`crate::mapfile`].

use crate::mapfile::{MapFormat, read_map_file};
use mesh_core::{Correspondence, Density, MatchError, Matcher, Shape};
use std::path::{Path, PathBuf};

/// A directory of map files as a [`Matcher`]: its `correspond` reads the
/// file of the target's pair (the target [`Shape`]'s name).
#[derive(Clone, Debug)]
pub struct MapDirectory {
    name: String,
    dir: PathBuf,
    format: Option<MapFormat>,
}

impl MapDirectory {
    /// The maps of method `name` in `dir`, read in `format` (else each
    /// file's header, else by points per line).
    pub fn new(name: &str, dir: impl Into<PathBuf>, format: Option<MapFormat>) -> Self {
        Self {
            name: name.to_string(),
            dir: dir.into(),
            format,
        }
    }

    /// The file of `pair` (`NNNN.class.k`).
    pub fn path(&self, pair: &str) -> PathBuf {
        self.dir.join(format!("{pair}.map"))
    }

    /// Whether the file of `pair` exists.
    pub fn has(&self, pair: &str) -> bool {
        Path::is_file(&self.path(pair))
    }
}

impl Matcher for MapDirectory {
    fn name(&self) -> &str {
        &self.name
    }

    /// Dense or sparse per file; dense is what most methods write.
    fn density(&self) -> Density {
        Density::Dense
    }

    fn correspond(
        &self,
        null: &Shape,
        target: &Shape,
        _cancel: &mesh_core::Cancel,
    ) -> Result<Correspondence, MatchError> {
        let path = self.path(target.name());
        let map = read_map_file(&path, self.format).map_err(|e| MatchError::Method(Box::new(e)))?;
        map.check(target.mesh(), null.mesh())
            .map_err(|e| MatchError::Method(Box::new(e)))?;
        Ok(map.correspondence)
    }
}
