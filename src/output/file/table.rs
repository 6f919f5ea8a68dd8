//! The full-precision table of a run (`--table FILE.arrow`): one row per particle and logged
//! step, in f64, as an Arrow IPC file that pandas, polars and pyarrow read without this tool.
//! The recording's `Points2D` are f32 and cannot show a wall distance of 1e-10; this can. In
//! space the rows have a third coordinate `z` and a third force component `fz`.
//!
//! Like a recording it is written under its partial name and renamed into place when complete;
//! every frame is one record batch written whole, so the partial file of a killed run holds whole
//! frames, and `confine recover` makes it a complete table.

use super::partial::{
    check_partial, check_target, clear_stale_recovery, describe_io, lock, open_locked, place,
    recovering_path, shown,
};
use super::partial::{partial_path, FileError};
use crate::physics::contact::ContactState;
use crate::physics::geometry::{BoundaryQuery, Domain};
use crate::physics::observer::{Frame, Observer, ObserverError, RunInfo};
use crate::physics::vectors::Vector;
use crate::scene::{Colouring, Scene};
use rayon::prelude::*;
use rerun::external::arrow::array::{
    ArrayRef, BooleanArray, DictionaryArray, Float64Array, RecordBatch, StringArray, UInt16Array,
    UInt32Array, UInt64Array, UInt8Array,
};
use rerun::external::arrow::datatypes::{
    DataType, Field, Schema, SchemaRef, UInt16Type, UInt8Type,
};
use rerun::external::arrow::error::ArrowError;
use rerun::external::arrow::ipc::reader::StreamReader;
use rerun::external::arrow::ipc::writer::FileWriter;
use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// About how many bytes a row takes in the file (13 columns; measured: 79 per row and a few
/// hundred per frame).
const BYTES_PER_ROW: f64 = 80.0;
const BYTES_PER_FRAME: f64 = 700.0;

/// The contact states as the `state` column names them.
const STATES: [&str; 3] = ["interior", "sliding", "free to leave"];

/// The bytes an Arrow IPC file starts with.
const MAGIC: &[u8; 6] = b"ARROW1";

/// About how many bytes the table of a run with `frames` logged steps of `n` particles takes.
pub fn estimated_table_bytes(frames: f64, n: usize) -> f64 {
    frames * (BYTES_PER_FRAME + BYTES_PER_ROW * n as f64)
}

/// The coordinates' and the force components' column names in dimension D.
const COORDINATES: [&str; 3] = ["x", "y", "z"];
const FORCES: [&str; 3] = ["fx", "fy", "fz"];

/// The columns, in order: what a reader gets.
fn schema<const D: usize>() -> Schema {
    let text = |key: DataType| DataType::Dictionary(Box::new(key), Box::new(DataType::Utf8));
    let f64_column = |name: &str| Field::new(name, DataType::Float64, false);
    let mut fields = vec![
        Field::new("step", DataType::UInt64, false),
        f64_column("time"),
        Field::new("particle", DataType::UInt32, false),
    ];
    fields.extend(COORDINATES[..D].iter().map(|name| f64_column(name)));
    fields.extend([
        Field::new("group", text(DataType::UInt16), false),
        Field::new("state", text(DataType::UInt8), false),
        Field::new("on_wall", DataType::Boolean, false),
        f64_column("wall_distance"),
        f64_column("f_dot_nu"),
    ]);
    fields.extend(FORCES[..D].iter().map(|name| f64_column(name)));
    fields.push(f64_column("energy"));
    Schema::new(fields)
}

/// The table of one run being written, in the plane (the default) or in space.
pub struct TableFile<W = Domain, const D: usize = 2> {
    target: PathBuf,
    partial: PathBuf,
    replace: bool,
    writer: Option<FileWriter<File>>,
    schema: SchemaRef,
    domain: W,
    colours: Colouring<D>,
    /// Every particle's group (index into `group_names`), set when the run starts.
    groups: UInt16Array,
    group_names: ArrayRef,
    state_names: ArrayRef,
    frames: u64,
    first_step: Option<u64>,
    last_step: Option<u64>,
    /// Why writing stopped; the partial file then holds every whole frame before it.
    failure: Option<FileError>,
}

/// Checks, touching nothing, that a table can be written to `target`.
pub fn check_table(target: &Path, replace: bool) -> Result<(), FileError> {
    check_target(target, replace)?;
    check_partial(target, &partial_path(target))
}

fn write_error(target: &Path, error: &ArrowError) -> FileError {
    let reason = match error {
        ArrowError::IoError(_, io) => describe_io(io),
        other => other.to_string(),
    };
    FileError::Write {
        path: shown(target),
        reason,
    }
}

impl<W: BoundaryQuery<D> + Clone + Sync, const D: usize> TableFile<W, D> {
    /// Starts the table of a run of `scene`; each particle's group (its species, or the red or
    /// blue of the scene's colouring rule) is known from the run's start.
    pub fn create(
        target: &Path,
        replace: bool,
        scene: &Scene<W, D>,
    ) -> Result<TableFile<W, D>, FileError> {
        check_table(target, replace)?;
        let partial = partial_path(target);
        let file = open_locked(target, &partial)?;
        let schema = Arc::new(schema::<D>());
        let writer = FileWriter::try_new(file, &schema).map_err(|e| write_error(target, &e))?;
        Ok(TableFile {
            target: target.to_path_buf(),
            partial,
            replace,
            writer: Some(writer),
            schema,
            domain: scene.setup.domain.clone(),
            colours: scene.colours.clone(),
            groups: UInt16Array::from(Vec::<u16>::new()),
            group_names: Arc::new(StringArray::from(scene.colours.group_names())),
            state_names: Arc::new(StringArray::from(STATES.to_vec())),
            frames: 0,
            first_step: None,
            last_step: None,
            failure: None,
        })
    }
}

impl<W, const D: usize> TableFile<W, D> {
    /// Where the table goes when complete.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Where it is written until it is complete.
    pub fn partial(&self) -> &Path {
        &self.partial
    }

    /// Whether no frame is written yet.
    pub fn is_empty(&self) -> bool {
        self.frames == 0
    }

    /// "steps 0 to 512 (3 frames)": what the file holds so far.
    pub fn holds(&self) -> String {
        match (self.first_step, self.last_step) {
            (Some(first), Some(last)) => format!(
                "steps {first} to {last} ({} frame{})",
                self.frames,
                if self.frames == 1 { "" } else { "s" }
            ),
            _ => "no frame".to_string(),
        }
    }
}

impl<W: BoundaryQuery<D> + Clone + Sync, const D: usize> TableFile<W, D> {
    fn batch(&self, frame: &Frame<'_, D>) -> Result<RecordBatch, ArrowError> {
        let pos = frame.current;
        let n = pos.len();
        let states = frame.contacts.states();
        let walls: Vec<(f64, f64)> = (0..n)
            .into_par_iter()
            .map(|i| {
                let nearest = self.domain.nearest(pos.get(i));
                (
                    -nearest.signed_distance,
                    frame.forces.get(i).dot(&nearest.normal),
                )
            })
            .collect();
        let state_index = |s: &ContactState| match s {
            ContactState::Interior => 0u8,
            ContactState::Sliding => 1,
            ContactState::Detaching => 2,
        };
        let mut columns: Vec<ArrayRef> = vec![
            Arc::new(UInt64Array::from(vec![frame.step; n])),
            Arc::new(Float64Array::from(vec![frame.time; n])),
            Arc::new(UInt32Array::from_iter_values(0..n as u32)),
        ];
        for k in 0..D {
            columns.push(Arc::new(Float64Array::from(pos.component(k).to_vec())));
        }
        columns.extend::<[ArrayRef; 5]>([
            Arc::new(DictionaryArray::<UInt16Type>::try_new(
                self.groups.clone(),
                Arc::clone(&self.group_names),
            )?),
            Arc::new(DictionaryArray::<UInt8Type>::try_new(
                UInt8Array::from_iter_values(states.iter().map(state_index)),
                Arc::clone(&self.state_names),
            )?),
            Arc::new(BooleanArray::from_iter(
                states.iter().map(|s| Some(s.on_wall())),
            )),
            Arc::new(Float64Array::from_iter_values(walls.iter().map(|w| w.0))),
            Arc::new(Float64Array::from_iter_values(walls.iter().map(|w| w.1))),
        ]);
        for k in 0..D {
            let component = |i: usize| -> f64 {
                let force: Vector<D> = frame.forces.get(i);
                force[k]
            };
            columns.push(Arc::new(Float64Array::from_iter_values(
                (0..n).map(component),
            )));
        }
        columns.push(Arc::new(Float64Array::from(vec![frame.energy; n])));
        RecordBatch::try_new(Arc::clone(&self.schema), columns)
    }

    /// Writes the rows of a logged step, whole, to the disk.
    pub fn write_frame(&mut self, frame: &Frame<'_, D>) -> Result<(), FileError> {
        let batch = self
            .batch(frame)
            .map_err(|e| write_error(&self.target, &e))?;
        let Some(writer) = self.writer.as_mut() else {
            return Ok(());
        };
        if let Err(error) = writer.write(&batch).and_then(|()| writer.flush()) {
            // The frame may be cut off in the file: no footer may follow it, and the partial
            // file keeps the whole frames before it for `confine recover`.
            self.writer = None;
            let error = write_error(&self.target, &error);
            self.failure = Some(error.clone());
            return Err(error);
        }
        self.frames += 1;
        self.first_step.get_or_insert(frame.step);
        self.last_step = Some(frame.step);
        Ok(())
    }
}

impl<W, const D: usize> TableFile<W, D> {
    /// Writes the footer and renames the table into place (never over a file that appeared
    /// meanwhile unless replacing was allowed). After a failed write the partial file stays,
    /// with every whole frame, for `confine recover`.
    pub fn finish(&mut self) -> Result<PathBuf, FileError> {
        let Some(mut writer) = self.writer.take() else {
            return match &self.failure {
                Some(failure) => Err(failure.clone()),
                None => Ok(self.target.clone()),
            };
        };
        let failed = |e: ArrowError| write_error(&self.target, &e);
        let written = writer
            .finish()
            .and_then(|()| writer.into_inner())
            .and_then(|file| {
                file.sync_all()
                    .map_err(|e| ArrowError::IoError(e.to_string(), e))
            });
        if let Err(error) = written {
            let error = failed(error);
            self.failure = Some(error.clone());
            return Err(error);
        }
        place(&self.partial, &self.target, self.replace)?;
        Ok(self.target.clone())
    }
}

/// The table as an observer of the run: the rows of every logged step.
pub struct TableRecorder<'a, W = Domain, const D: usize = 2>(pub &'a mut TableFile<W, D>);

impl<W: BoundaryQuery<D> + Clone + Sync, const D: usize> Observer<D> for TableRecorder<'_, W, D> {
    fn start(&mut self, run: &RunInfo<'_, D>) -> Result<(), ObserverError> {
        let colours = &self.0.colours;
        self.0.groups = run
            .initial
            .iter()
            .enumerate()
            .map(|(i, p)| colours.group_index(i, p) as u16)
            .collect();
        Ok(())
    }

    fn frame(&mut self, frame: &Frame<'_, D>) -> Result<(), ObserverError> {
        if frame.positions.is_some() {
            self.0.write_frame(frame)?;
        }
        Ok(())
    }
}

/// Whether `path` is the (partial) file of a table rather than of a recording.
pub fn is_table(path: &Path) -> bool {
    let mut start = [0u8; 6];
    File::open(path)
        .and_then(|mut f| f.read_exact(&mut start))
        .is_ok_and(|()| &start == MAGIC)
}

/// What [`recover_table`] did.
#[derive(Debug, Clone, PartialEq)]
pub struct RecoveredTable {
    /// Whole frames written.
    pub frames: usize,
    /// Rows in them.
    pub rows: usize,
    /// The complete table.
    pub written: PathBuf,
}

/// Turns the partial table of a run that was killed into a complete table at `target`: every
/// whole frame it holds. The partial file is removed once the table is in place.
pub fn recover_table(
    partial: &Path,
    target: &Path,
    replace: bool,
) -> Result<RecoveredTable, FileError> {
    let failed = |reason: String| FileError::Recover {
        path: shown(partial),
        reason,
    };
    let mut input = File::open(partial).map_err(|e| failed(e.to_string()))?;
    if !lock(&input, false).map_err(|e| failed(e.to_string()))? {
        return Err(failed(
            "a run is still writing it; wait for that run to end".to_string(),
        ));
    }
    // After its magic, padded with zeros to the writer's alignment, an IPC file is an IPC
    // stream, whose first message starts with the continuation marker 0xFFFFFFFF; a killed
    // run's stream ends after its last whole frame, or inside a frame that was being written.
    let mut header = [0u8; 128];
    input
        .read_exact(&mut header)
        .map_err(|_| failed("it is too short to hold a table".to_string()))?;
    let stream_start = header[MAGIC.len()..]
        .iter()
        .position(|&b| b != 0)
        .map(|k| k + MAGIC.len())
        .filter(|&k| header[k..].starts_with(&[0xFF; 4]))
        .ok_or_else(|| failed("it holds no table after its header".to_string()))?;
    input
        .seek(SeekFrom::Start(stream_start as u64))
        .map_err(|e| failed(e.to_string()))?;
    let reader = StreamReader::try_new(BufReader::new(input), None)
        .map_err(|e| failed(format!("it holds no table: {e}")))?;
    let schema = reader.schema();
    // The complete table is written beside the target under its own temporary name, which is
    // never the partial file being read.
    let scratch = recovering_path(target);
    clear_stale_recovery(&scratch);
    check_target(target, replace)?;
    check_partial(target, &scratch)?;
    let out = open_locked(target, &scratch)?;
    let mut writer = FileWriter::try_new(out, &schema).map_err(|e| write_error(target, &e))?;
    let (mut frames, mut rows) = (0, 0);
    for batch in reader {
        let Ok(batch) = batch else { break };
        writer.write(&batch).map_err(|e| write_error(target, &e))?;
        frames += 1;
        rows += batch.num_rows();
    }
    if frames == 0 {
        drop(writer);
        let _ = std::fs::remove_file(&scratch);
        return Err(failed("it holds no whole frame".to_string()));
    }
    writer.finish().map_err(|e| write_error(target, &e))?;
    let mut file = writer.into_inner().map_err(|e| write_error(target, &e))?;
    file.flush()
        .and_then(|()| file.sync_all())
        .map_err(|e| write_error(target, &ArrowError::IoError(e.to_string(), e)))?;
    place(&scratch, target, replace)?;
    std::fs::remove_file(partial).map_err(|e| failed(e.to_string()))?;
    Ok(RecoveredTable {
        frames,
        rows,
        written: target.to_path_buf(),
    })
}
