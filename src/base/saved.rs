//! The plug-ins' saved states: a versioned blob per plug-in name, which only that plug-in
//! reads. A checkpoint holds one [`SavedState`] beside the simulation's state.

use serde::Serialize;
use serde::de::DeserializeOwned;
use std::collections::BTreeMap;

/// One plug-in's state: the layout version it wrote, and its bytes (postcard).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Blob {
    pub version: u32,
    pub bytes: Vec<u8>,
}

/// The plug-ins' states of a checkpoint, by plug-in name (LAMMPS keeps each fix's blob in a
/// restart file the same way): each plug-in writes and reads its own, and the checkpoint code
/// knows none of them.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SavedState {
    blobs: BTreeMap<String, Blob>,
    /// The plug-ins whose blob is part of the simulation's state (modifiers, [`SavedState::
    /// mark_state`]): a run without one of them must not go on from this state.
    state: Vec<String>,
}

impl SavedState {
    /// [`SavedState::get`] of `saved`, if there is one (a resume), else `None` (a fresh run).
    pub fn of<T: DeserializeOwned>(
        saved: Option<&SavedState>,
        name: &str,
        version: u32,
    ) -> Result<Option<T>, StateError> {
        saved.map_or(Ok(None), |s| s.get(name, version))
    }

    /// Keeps `value` as plug-in `name`'s state, in its layout `version` (bump it whenever the
    /// type's layout changes, so that an older state is refused by name instead of misread).
    pub fn put<T: Serialize>(
        &mut self,
        name: &str,
        version: u32,
        value: &T,
    ) -> Result<(), StateError> {
        if self.blobs.contains_key(name) {
            return Err(StateError::Duplicate(name.to_string()));
        }
        // Serialising numbers, strings and vectors into memory cannot fail.
        let bytes = postcard::to_stdvec(value).unwrap_or_default();
        self.blobs.insert(name.to_string(), Blob { version, bytes });
        Ok(())
    }

    /// Plug-in `name`'s state, read as layout `version`; `None` when the checkpoint holds none.
    pub fn get<T: DeserializeOwned>(
        &self,
        name: &str,
        version: u32,
    ) -> Result<Option<T>, StateError> {
        let Some(blob) = self.blobs.get(name) else {
            return Ok(None);
        };
        if blob.version != version {
            return Err(StateError::Version {
                name: name.to_string(),
                found: blob.version,
                reads: version,
            });
        }
        postcard::from_bytes(&blob.bytes)
            .map(Some)
            .map_err(|e| StateError::Decode {
                name: name.to_string(),
                detail: e.to_string(),
            })
    }

    /// The names of the plug-ins whose state it holds, in order.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.blobs.keys().map(String::as_str)
    }

    /// Marks plug-in `name`'s blob as part of the simulation's state (a modifier's: what it
    /// inserted, removed or changed goes on with it), as [`SavedState::check_known`] reads.
    pub fn mark_state(&mut self, name: &str) {
        if !self.state.iter().any(|n| n == name) {
            self.state.push(name.to_string());
        }
    }

    /// Refuses a state that holds a plug-in of the simulation's state ([`SavedState::
    /// mark_state`]) not among `known` (the run's plug-ins): going on without it would
    /// silently drop what it had done. An observer's blob the run does not read (an output no
    /// longer asked for, as a resume may change the output settings) is left.
    pub fn check_known<'a>(&self, known: impl Iterator<Item = &'a str>) -> Result<(), StateError> {
        let known: Vec<&str> = known.collect();
        let unknown: Vec<String> = self
            .state
            .iter()
            .filter(|n| !known.contains(&n.as_str()))
            .map(|n| format!("`{n}`"))
            .collect();
        match unknown.is_empty() {
            true => Ok(()),
            false => Err(StateError::Unknown {
                names: unknown.join(", "),
            }),
        }
    }
}

/// Why a plug-in's state cannot be saved or read.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum StateError {
    #[error(
        "two plug-ins of this run save their state under the name `{0}`. Fix: give one of them \
         another name (Observer::name / Modifier::name)"
    )]
    Duplicate(String),
    #[error(
        "the checkpoint holds the state of `{name}` in layout version {found}, and this tumble's \
         `{name}` reads version {reads}. Fix: resume it with the tumble version that wrote it"
    )]
    Version {
        name: String,
        found: u32,
        reads: u32,
    },
    #[error(
        "the checkpoint's state of `{name}` cannot be decoded ({detail}): it was written by \
         another version of tumble, or the file is damaged. Fix: resume it with the tumble \
         version that wrote it, or from the checkpoint before"
    )]
    Decode { name: String, detail: String },
    #[error(
        "the checkpoint holds the state of {names}, which changes the simulation and which this \
         run does not have: it was written for another case (with that feature), or by a tumble \
         build that has it. Fix: resume it with the case and the tumble that wrote it"
    )]
    Unknown { names: String },
}
