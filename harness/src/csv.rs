//! CSV files written in whole rows, formatted where the rows are made or on a thread of the
//! file's own.
//!
//! A run's results.csv takes a row every other step at the default interval, and printing
//! eight numbers exactly costs about twice what the step itself does. On a thread of its own
//! ([`CsvWriter::in_background`]) that work runs beside the stepping loop, which only hands
//! over the cells in blocks. Either way the file grows in whole rows, so a run stopped at any
//! moment leaves a file that is valid up to its last row.

use std::fs::File;
use std::io::{Seek, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError, Sender, SyncSender};
use std::thread::JoinHandle;
use std::time::Duration;

use crate::error::{HarnessError, Result};

/// Bytes of whole rows collected before one write.
const FLUSH_BYTES: usize = 64 * 1024;

/// Cells handed to a background writer at a time: about 1 000 rows of results.csv in 128 KiB.
const BLOCK_CELLS: usize = 8192;

/// Blocks on their way to a background writer before the producer waits: memory stays
/// bounded (about 1 MiB a file) when the disk is slower than the run.
const BLOCKS_IN_FLIGHT: usize = 4;

/// How long an idle background writer sleeps between looks at its blocks: from the shortest
/// while blocks come, doubling to the longest while none do.
///
/// Why it polls: a thread parked on a channel is woken by the sender's futex call, which on
/// this kind of machine (a VM with two vCPUs) costs the sending loop 13-18 us a block,
/// 1.5 ms of a 44 ms run of 100 000 rows. A writer that sleeps on a timer of its own is
/// woken on its own core; the loop's hand-over is a few atomic operations. A flush or the
/// end still wakes it at once (it waits for those on a channel of their own). At the
/// longest interval the four blocks in flight last 4 096 rows: a loop that fills them
/// faster waits, as it would for a slow disk.
const POLL_S: (f64, f64) = (100e-6, 2e-3);

/// One CSV cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Cell {
    /// The shortest text that reads back to the same f64.
    Real(f64),
    /// Fixed-point with this many digits after the point (a byte: a cell is 16 bytes).
    Fixed(f64, u8),
    Int(i64),
    Bool(bool),
}

/// A CSV file written in whole rows.
#[derive(Debug)]
pub struct CsvWriter {
    path: PathBuf,
    sink: Sink,
}

#[derive(Debug)]
enum Sink {
    /// Rows formatted as they come.
    Inline(FileSink),
    /// Rows formatted by a thread of the file's own.
    Background(Background),
    /// Between two states while one is being replaced, and for good after a failed
    /// [`CsvWriter::cut_back`].
    Moved,
}

impl CsvWriter {
    /// A new file with a header row of quoted names.
    pub fn create(path: &Path, header: &[&str]) -> Result<Self> {
        let file = File::create(path).map_err(|e| HarnessError::io(path, e))?;
        let mut sink = FileSink::new(file);
        let names: Vec<String> = header.iter().map(|h| format!("\"{h}\"")).collect();
        sink.buffer.extend_from_slice(names.join(",").as_bytes());
        sink.buffer.push(b'\n');
        sink.flush().map_err(|e| HarnessError::io(path, e))?;
        Ok(Self {
            path: path.to_path_buf(),
            sink: Sink::Inline(sink),
        })
    }

    /// Continue a file written by an earlier run, cut back to its first `len` bytes (the rows
    /// that existed at a checkpoint).
    pub fn resume(path: &Path, len: u64) -> Result<Self> {
        let file = std::fs::OpenOptions::new()
            .write(true)
            .open(path)
            .map_err(|e| HarnessError::io(path, e))?;
        let mut sink = FileSink::new(file);
        sink.cut_back(path, len)?;
        Ok(Self {
            path: path.to_path_buf(),
            sink: Sink::Inline(sink),
        })
    }

    /// Open a file written by an earlier run as it is, to append to (a resume then cuts it
    /// back with [`CsvWriter::cut_back`]).
    pub fn reopen(path: &Path) -> Result<Self> {
        let len = std::fs::metadata(path)
            .map_err(|e| HarnessError::io(path, e))?
            .len();
        Self::resume(path, len)
    }

    /// The same file, its rows formatted and written from now on by a thread of its own.
    pub fn in_background(mut self) -> Result<Self> {
        if let Sink::Inline(sink) = std::mem::replace(&mut self.sink, Sink::Moved) {
            self.sink = Sink::Background(Background::start(&self.path, sink)?);
        }
        Ok(self)
    }

    /// Cut the file back to its first `len` bytes and go on writing there (a resume from a
    /// checkpoint that recorded `len`).
    pub fn cut_back(&mut self, len: u64) -> Result<()> {
        match std::mem::replace(&mut self.sink, Sink::Moved) {
            Sink::Inline(mut sink) => {
                sink.cut_back(&self.path, len)?;
                self.sink = Sink::Inline(sink);
            }
            Sink::Background(background) => {
                let mut sink = background.stop(&self.path)?;
                sink.cut_back(&self.path, len)?;
                self.sink = Sink::Background(Background::start(&self.path, sink)?);
            }
            Sink::Moved => return Err(closed(&self.path)),
        }
        Ok(())
    }

    /// Append one row.
    pub fn row(&mut self, cells: impl IntoIterator<Item = Cell>) -> Result<()> {
        match &mut self.sink {
            Sink::Inline(sink) => sink
                .push_row(cells)
                .map_err(|e| HarnessError::io(&self.path, e)),
            Sink::Background(background) => background.push_row(&self.path, cells),
            Sink::Moved => Err(closed(&self.path)),
        }
    }

    /// Append one row of reals, each as [`Cell::Real`] prints it: the row every results.csv
    /// point writes, handed to a background writer as one copy of its values (no cells).
    #[inline]
    pub fn reals(&mut self, row: &[f64]) -> Result<()> {
        match &mut self.sink {
            Sink::Inline(sink) => sink
                .push_row(row.iter().map(|&x| Cell::Real(x)))
                .map_err(|e| HarnessError::io(&self.path, e)),
            Sink::Background(background) => background.push_reals(&self.path, row),
            Sink::Moved => Err(closed(&self.path)),
        }
    }

    /// Write the whole rows collected so far (for a background writer: wait until it has).
    pub fn flush(&mut self) -> Result<()> {
        self.written().map(|_| ())
    }

    /// Bytes in the file after writing every row so far.
    pub fn written(&mut self) -> Result<u64> {
        match &mut self.sink {
            Sink::Inline(sink) => sink
                .flush()
                .and_then(|()| sink.file.stream_position())
                .map_err(|e| HarnessError::io(&self.path, e)),
            Sink::Background(background) => background.written(&self.path),
            Sink::Moved => Err(closed(&self.path)),
        }
    }
}

impl Drop for CsvWriter {
    /// The rows not yet written are written (a run that ended on an error keeps them); a
    /// failure here was already reported by the last [`CsvWriter::flush`] or is reported by
    /// none.
    fn drop(&mut self) {
        match std::mem::replace(&mut self.sink, Sink::Moved) {
            Sink::Inline(mut sink) => {
                let _ = sink.flush();
            }
            Sink::Background(background) => {
                let _ = background.stop(&self.path);
            }
            Sink::Moved => {}
        }
    }
}

/// The file and the whole rows formatted for it but not yet written.
#[derive(Debug)]
struct FileSink {
    file: File,
    buffer: Vec<u8>,
}

impl FileSink {
    fn new(file: File) -> Self {
        Self {
            file,
            buffer: Vec::with_capacity(2 * FLUSH_BYTES),
        }
    }

    /// Drop the rows not yet written and cut the file back to its first `len` bytes.
    fn cut_back(&mut self, path: &Path, len: u64) -> Result<()> {
        self.buffer.clear();
        let actual = self
            .file
            .metadata()
            .map_err(|e| HarnessError::io(path, e))?
            .len();
        if actual < len {
            return Err(HarnessError::Checkpoint {
                path: path.to_path_buf(),
                message: format!(
                    "{actual} bytes, shorter than the {len} bytes the checkpoint recorded"
                ),
            });
        }
        self.file
            .set_len(len)
            .and_then(|()| self.file.seek(std::io::SeekFrom::End(0)))
            .map_err(|e| HarnessError::io(path, e))?;
        Ok(())
    }

    /// Format one row into the buffer, and write the buffer once it is full. A row of no
    /// cells is none (CSV has no empty records; a background writer could not tell it).
    fn push_row(&mut self, cells: impl IntoIterator<Item = Cell>) -> std::io::Result<()> {
        let start = self.buffer.len();
        for (i, cell) in cells.into_iter().enumerate() {
            if i > 0 {
                self.buffer.push(b',');
            }
            match cell {
                // The shortest text that reads back to the same f64: exact, and a tenth of
                // the cost of a fixed 13-digit exponent format.
                Cell::Real(x) => self
                    .buffer
                    .extend_from_slice(zmij::Buffer::new().format(x).as_bytes()),
                Cell::Fixed(x, digits) => push_fixed(&mut self.buffer, x, digits)?,
                Cell::Int(i) => write!(self.buffer, "{i}")?,
                Cell::Bool(b) => self.buffer.push(if b { b'1' } else { b'0' }),
            }
        }
        if self.buffer.len() == start {
            return Ok(());
        }
        self.buffer.push(b'\n');
        if self.buffer.len() >= FLUSH_BYTES {
            self.flush()?;
        }
        Ok(())
    }

    /// Write the buffer; after a failure its rows are dropped, not tried again (a retry
    /// after a partial write would repeat part of a row).
    fn flush(&mut self) -> std::io::Result<()> {
        let written = self.file.write_all(&self.buffer);
        self.buffer.clear();
        written
    }
}

/// `x` with `digits` digits after the point, as `format!("{x:.digits$}")` prints it (the
/// exact binary value rounded half to even), without the standard formatter where the
/// result is sure: a cycles.csv row has eight such cells, and that formatter often takes its
/// bignum path (about 1 500 instructions a cell on average in a run's profile).
///
/// The fast path scales by 10^digits (exact for digits <= 22) in one rounded product: below
/// 2^40 its error is at most 2^-13, so where the scaled value's fraction is more than 2^-12
/// from one half, it rounds to the integer the exact value rounds to. Elsewhere (near a tie,
/// large or non-finite values, more than 15 digits) the standard formatter prints it.
fn push_fixed(buffer: &mut Vec<u8>, x: f64, digits: u8) -> std::io::Result<()> {
    const LIMIT: f64 = (1u64 << 40) as f64;
    const MARGIN: f64 = 1.0 / 4096.0;
    let scale = 10f64.powi(i32::from(digits));
    let scaled = x.abs() * scale;
    let fraction = scaled - scaled.floor();
    if digits > 15 || scaled.is_nan() || scaled >= LIMIT || (fraction - 0.5).abs() <= MARGIN {
        let digits = usize::from(digits);
        return write!(buffer, "{x:.digits$}");
    }
    // Below 2^40 and with the tie ruled out: `round` is the exact value's nearest integer.
    let units = scaled.round() as u64;
    let divisor = 10u64.pow(u32::from(digits));
    if x.is_sign_negative() {
        buffer.push(b'-');
    }
    push_decimal(buffer, units / divisor, 1);
    if digits > 0 {
        buffer.push(b'.');
        push_decimal(buffer, units % divisor, usize::from(digits));
    }
    Ok(())
}

/// `n` in decimal, with leading zeros to at least `width` digits.
fn push_decimal(buffer: &mut Vec<u8>, mut n: u64, width: usize) {
    let mut text = [b'0'; 20];
    let mut start = text.len();
    while n > 0 {
        start -= 1;
        text[start] = b'0' + (n % 10) as u8;
        n /= 10;
    }
    let start = start.min(text.len().saturating_sub(width));
    buffer.extend_from_slice(&text[start..]);
}

/// Whole rows for a background writer, `width` values each.
enum Block {
    Cells {
        cells: Vec<Cell>,
        width: usize,
    },
    /// Rows of reals only ([`CsvWriter::reals`]).
    Reals {
        values: Vec<f64>,
        width: usize,
    },
}

impl Block {
    /// Its buffer, emptied, to go back to the producer.
    fn emptied(self) -> Spare {
        match self {
            Block::Cells { mut cells, .. } => {
                cells.clear();
                Spare::Cells(cells)
            }
            Block::Reals { mut values, .. } => {
                values.clear();
                Spare::Reals(values)
            }
        }
    }
}

/// An emptied block's buffer on its way back to the producer.
enum Spare {
    Cells(Vec<Cell>),
    Reals(Vec<f64>),
}

impl Spare {
    /// A buffer for a block of cells, if this is one.
    fn cells(self) -> Option<Vec<Cell>> {
        match self {
            Spare::Cells(cells) => Some(cells),
            Spare::Reals(_) => None,
        }
    }

    /// A buffer for a block of reals, if this is one.
    fn reals(self) -> Option<Vec<f64>> {
        match self {
            Spare::Reals(values) => Some(values),
            Spare::Cells(_) => None,
        }
    }
}

/// What the producer asks a background writer besides writing blocks.
enum Control {
    /// Write every block sent before this and answer with the file's length.
    Flush,
}

/// The producer's side of a background writer: the block being filled, the channels to and
/// from the thread, and the thread.
#[derive(Debug)]
struct Background {
    block: Vec<Cell>,
    /// The rows of reals being collected: at most one of `block` and `reals` holds rows.
    reals: Vec<f64>,
    /// Values per row of whichever holds rows (0 while both are empty).
    width: usize,
    /// Blocks: the writer only looks (never waits) here, so a send wakes no thread.
    to_writer: SyncSender<Block>,
    /// Flushes: the writer waits here between its looks, so a flush is served at once.
    control: Sender<Control>,
    /// The writer's answers to [`Message::Flush`].
    answers: Receiver<std::io::Result<u64>>,
    /// Emptied blocks coming back, so a long run allocates none after its first few.
    spare: Receiver<Spare>,
    /// Set by the writer when a write failed: the next block sent asks it why.
    failed: Arc<AtomicBool>,
    thread: JoinHandle<FileSink>,
}

impl Background {
    fn start(path: &Path, sink: FileSink) -> Result<Self> {
        let (to_writer, blocks) = std::sync::mpsc::sync_channel(BLOCKS_IN_FLIGHT);
        let (control, requests) = std::sync::mpsc::channel();
        let (answer, answers) = std::sync::mpsc::channel();
        let (give_back, spare) = std::sync::mpsc::channel();
        let failed = Arc::new(AtomicBool::new(false));
        let writer = Writer {
            sink,
            failed: failed.clone(),
            error: None,
        };
        let name = path
            .file_name()
            .map_or_else(|| "csv".into(), |n| n.to_string_lossy().into_owned());
        let thread = std::thread::Builder::new()
            .name(name)
            .spawn(move || writer.serve(&blocks, &requests, &answer, &give_back))
            .map_err(|e| HarnessError::io(path, e))?;
        Ok(Self {
            block: Vec::new(),
            reals: Vec::new(),
            width: 0,
            to_writer,
            control,
            answers,
            spare,
            failed,
            thread,
        })
    }

    fn push_row(&mut self, path: &Path, cells: impl IntoIterator<Item = Cell>) -> Result<()> {
        if !self.reals.is_empty() {
            // A row of cells after rows of reals starts a block of its own.
            self.send(path)?;
        }
        if self.block.capacity() == 0 {
            // A file that writes cells gets a block's room once (results.csv never does).
            self.block.reserve(BLOCK_CELLS);
        }
        let before = self.block.len();
        self.block.extend(cells);
        let width = self.block.len() - before;
        if width == 0 {
            return Ok(());
        }
        if self.width == 0 {
            self.width = width;
        } else if width != self.width {
            // A row of another width starts a block of its own.
            let row: Vec<Cell> = self.block.drain(before..).collect();
            self.send(path)?;
            self.block.extend(row);
            self.width = width;
        }
        if self.block.len() + self.width > BLOCK_CELLS {
            self.send(path)?;
        }
        Ok(())
    }

    /// [`Background::push_row`] of reals: one copy into the block of reals.
    #[inline]
    fn push_reals(&mut self, path: &Path, row: &[f64]) -> Result<()> {
        if row.len() != self.width || !self.block.is_empty() {
            if row.is_empty() {
                return Ok(());
            }
            self.start_reals(path, row.len())?;
        }
        self.reals.extend_from_slice(row);
        if self.reals.len() + self.width > BLOCK_CELLS {
            self.send(path)?;
        }
        Ok(())
    }

    /// Rows of reals `width` long from now on: what was collected before goes first.
    #[cold]
    fn start_reals(&mut self, path: &Path, width: usize) -> Result<()> {
        self.send(path)?;
        self.width = width;
        if self.reals.capacity() == 0 {
            self.reals.reserve(BLOCK_CELLS);
        }
        Ok(())
    }

    /// Hand the rows collected over (none: nothing is sent).
    fn send(&mut self, path: &Path) -> Result<()> {
        if self.block.is_empty() && self.reals.is_empty() {
            return Ok(());
        }
        if self.failed.load(Ordering::Relaxed) {
            return self.written(path).map(|_| ());
        }
        let width = std::mem::take(&mut self.width);
        let spare = self.spare.try_recv().ok();
        let block = if self.reals.is_empty() {
            let cells = take_rows(&mut self.block, spare.and_then(Spare::cells));
            Block::Cells { cells, width }
        } else {
            let values = take_rows(&mut self.reals, spare.and_then(Spare::reals));
            Block::Reals { values, width }
        };
        self.to_writer.send(block).map_err(|_| writer_gone(path))
    }

    fn written(&mut self, path: &Path) -> Result<u64> {
        let failed = self.failed.load(Ordering::Relaxed);
        if !failed {
            self.send(path)?;
        }
        self.control
            .send(Control::Flush)
            .map_err(|_| writer_gone(path))?;
        match self.answers.recv() {
            Ok(Ok(len)) => Ok(len),
            Ok(Err(e)) => Err(HarnessError::io(path, e)),
            Err(_) => Err(writer_gone(path)),
        }
    }

    /// Write what is left, end the thread and take the file back.
    fn stop(mut self, path: &Path) -> Result<FileSink> {
        let sent = self.send(path);
        let Self {
            to_writer,
            control,
            thread,
            ..
        } = self;
        drop(to_writer);
        drop(control);
        let sink = thread.join().map_err(|_| writer_gone(path))?;
        sent.map(|()| sink)
    }
}

/// The rows collected in `buffer`, which is left empty with room for a block: the `spare`
/// buffer where an emptied one came back, else a new one.
fn take_rows<T>(buffer: &mut Vec<T>, spare: Option<Vec<T>>) -> Vec<T> {
    std::mem::replace(
        buffer,
        spare.unwrap_or_else(|| Vec::with_capacity(BLOCK_CELLS)),
    )
}

fn writer_gone(path: &Path) -> HarnessError {
    HarnessError::io(
        path,
        std::io::Error::other("the thread writing this file ended early"),
    )
}

fn closed(path: &Path) -> HarnessError {
    HarnessError::io(
        path,
        std::io::Error::other("closed after an earlier failure to cut it back"),
    )
}

/// The background thread's side: formats the blocks it receives into the file.
struct Writer {
    sink: FileSink,
    failed: Arc<AtomicBool>,
    /// The first failed write: every later answer reports it, and nothing more is written
    /// (rows after a gap would make the file a lie).
    error: Option<(std::io::ErrorKind, String)>,
}

impl Writer {
    fn serve(
        mut self,
        blocks: &Receiver<Block>,
        requests: &Receiver<Control>,
        answer: &Sender<std::io::Result<u64>>,
        give_back: &Sender<Spare>,
    ) -> FileSink {
        let (shortest, longest) = (
            Duration::from_secs_f64(POLL_S.0),
            Duration::from_secs_f64(POLL_S.1),
        );
        let mut sleep = shortest;
        loop {
            let wrote = self.write_waiting(blocks, give_back);
            sleep = if wrote {
                shortest
            } else {
                (sleep * 2).min(longest)
            };
            match requests.recv_timeout(sleep) {
                Ok(Control::Flush) => {
                    // Every block sent before the flush is in the channel by now.
                    self.write_waiting(blocks, give_back);
                    let result = match &self.error {
                        Some((kind, text)) => Err(std::io::Error::new(*kind, text.clone())),
                        None => self
                            .sink
                            .flush()
                            .and_then(|()| self.sink.file.stream_position()),
                    };
                    if let Err(e) = &result {
                        self.fail(e);
                    }
                    let _ = answer.send(result);
                }
                Err(RecvTimeoutError::Timeout) => {}
                Err(RecvTimeoutError::Disconnected) => {
                    // The producer is done: what it sent last, then the end.
                    self.write_waiting(blocks, give_back);
                    break;
                }
            }
        }
        if self.error.is_none() {
            let _ = self.sink.flush();
        } else {
            self.sink.buffer.clear();
        }
        self.sink
    }

    /// Write the blocks waiting in the channel and give them back; whether there were any.
    fn write_waiting(&mut self, blocks: &Receiver<Block>, give_back: &Sender<Spare>) -> bool {
        let mut wrote = false;
        while let Ok(block) = blocks.try_recv() {
            wrote = true;
            let written = match &block {
                Block::Cells { cells, width } => self.write_rows(cells, *width, |&c| c),
                Block::Reals { values, width } => {
                    self.write_rows(values, *width, |&x| Cell::Real(x))
                }
            };
            if let Err(e) = written {
                self.fail(&e);
            }
            let _ = give_back.send(block.emptied());
        }
        wrote
    }

    /// Format `values` as rows of `width`, each value the cell `cell` makes of it (nothing
    /// after an earlier failure).
    fn write_rows<T>(
        &mut self,
        values: &[T],
        width: usize,
        cell: impl Fn(&T) -> Cell + Copy,
    ) -> std::io::Result<()> {
        if self.error.is_some() || width == 0 {
            return Ok(());
        }
        for row in values.chunks_exact(width) {
            self.sink.push_row(row.iter().map(cell))?;
        }
        Ok(())
    }

    fn fail(&mut self, e: &std::io::Error) {
        if self.error.is_none() {
            self.error = Some((e.kind(), e.to_string()));
        }
        self.failed.store(true, Ordering::Relaxed);
    }
}

#[cfg(test)]
mod tests {
    // Test code: a failed unwrap is a failed test.
    #![allow(clippy::unwrap_used)]

    use super::*;

    #[test]
    fn fixed_cells_print_as_rusts_own_formatter_does() {
        // Values of cycles.csv's kinds (forces in N, errors in %, crack lengths in m), their
        // negatives, exact ties and near-ties, and values past the fast path's range.
        let mut values = vec![
            0.0,
            -0.0,
            0.5,
            1.5,
            2.5,
            -2.5,
            0.125,
            0.375,
            1e-7,
            -1e-7,
            0.00005,
            0.00015,
            1e12,
            1.1e15,
            1e300,
            -1e300,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            8000.00005,
            4999.99995,
            0.0119,
            0.0317,
            0.012_345_678_9,
        ];
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        for _ in 0..200_000 {
            // xorshift: a spread of magnitudes and of last digits.
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let mantissa = (state >> 11) as f64 / (1u64 << 53) as f64;
            let exponent = (state % 24) as i32 - 12;
            values.push((mantissa - 0.5) * 10f64.powi(exponent));
        }
        for &x in &values {
            for digits in [0u8, 1, 4, 6, 9, 15, 17] {
                let mut got = Vec::new();
                push_fixed(&mut got, x, digits).unwrap();
                let want = format!("{x:.prec$}", prec = usize::from(digits));
                assert_eq!(
                    String::from_utf8(got).unwrap(),
                    want,
                    "{x:e} to {digits} digits"
                );
            }
        }
    }

    #[test]
    fn a_cell_is_two_words() {
        // The blocks handed to a background writer are cells: their size is its memory.
        assert_eq!(std::mem::size_of::<Cell>(), 16);
    }

    fn rows(writer: &mut CsvWriter, from: i64, to: i64) {
        for i in from..to {
            writer
                .row([
                    Cell::Int(i),
                    Cell::Real(i as f64 / 7.0),
                    Cell::Fixed(0.5, 3),
                ])
                .unwrap();
        }
    }

    /// The rows [`rows`] writes, from Rust's own shortest round-trip printing.
    fn expected(from: i64, to: i64) -> String {
        (from..to)
            .map(|i| format!("{i},{:?},0.500\n", i as f64 / 7.0))
            .collect()
    }

    /// Equal texts, or the first line where they differ.
    fn same_text(got: &str, want: &str) {
        if let Some((k, (g, w))) = got
            .lines()
            .zip(want.lines())
            .enumerate()
            .find(|(_, (g, w))| g != w)
        {
            panic!("line {}: {g:?}, expected {w:?}", k + 1);
        }
        assert_eq!(got.len(), want.len());
    }

    #[test]
    fn csv_rows_are_whole_and_quoted_header() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.csv");
        let mut w = CsvWriter::create(&path, &["time", "y"]).unwrap();
        w.row([Cell::Real(0.5), Cell::Int(3)]).unwrap();
        w.row([Cell::Bool(true), Cell::Bool(false)]).unwrap();
        w.row([]).unwrap();
        w.flush().unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(text, "\"time\",\"y\"\n0.5,3\n1,0\n");
    }

    #[test]
    fn a_background_writer_writes_what_the_inline_one_does() {
        let dir = tempfile::tempdir().unwrap();
        let (inline, background) = (dir.path().join("i.csv"), dir.path().join("b.csv"));
        let mut a = CsvWriter::create(&inline, &["i", "x", "c"]).unwrap();
        let mut b = CsvWriter::create(&background, &["i", "x", "c"])
            .unwrap()
            .in_background()
            .unwrap();
        // Many blocks, an empty row and a row of another width among them, and the length
        // asked midway.
        for w in [&mut a, &mut b] {
            rows(w, 0, 3000);
            w.row([]).unwrap();
            w.row([Cell::Int(-1)]).unwrap();
            rows(w, 3000, 3001);
        }
        let (la, lb) = (a.written().unwrap(), b.written().unwrap());
        assert_eq!(la, lb);
        assert_eq!(lb, std::fs::metadata(&background).unwrap().len());
        for w in [&mut a, &mut b] {
            rows(w, 3001, 9000);
        }
        drop((a, b));
        let text = std::fs::read_to_string(&background).unwrap();
        same_text(&text, &std::fs::read_to_string(&inline).unwrap());
        let want = format!(
            "\"i\",\"x\",\"c\"\n{}-1\n{}",
            expected(0, 3000),
            expected(3000, 9000)
        );
        same_text(&text, &want);
    }

    #[test]
    fn rows_of_reals_are_the_rows_of_real_cells_inline_and_in_background() {
        let dir = tempfile::tempdir().unwrap();
        let paths = ["cells.csv", "inline.csv", "background.csv"].map(|n| dir.path().join(n));
        let mut cells = CsvWriter::create(&paths[0], &["t", "x"]).unwrap();
        let mut inline = CsvWriter::create(&paths[1], &["t", "x"]).unwrap();
        let mut background = CsvWriter::create(&paths[2], &["t", "x"])
            .unwrap()
            .in_background()
            .unwrap();
        let real = |i: usize| (i as f64).mul_add(0.37, -1e-7 * i as f64) / 3.0;
        // Blocks of reals full and part-full, rows of cells of the same and of other widths
        // between them, an empty row of reals, the length asked midway.
        for k in 0..4000 {
            let row = [real(k), -real(k + 1), real(k) * 1e9];
            let width = if k % 1500 < 1000 { 2 } else { 3 };
            cells
                .row(row[..width].iter().map(|&x| Cell::Real(x)))
                .unwrap();
            for w in [&mut inline, &mut background] {
                w.reals(&row[..width]).unwrap();
            }
            if k % 997 == 0 {
                for w in [&mut cells, &mut inline, &mut background] {
                    w.row([Cell::Bool(true)]).unwrap();
                    w.row([Cell::Int(k as i64), Cell::Real(real(k))]).unwrap();
                    w.reals(&[]).unwrap();
                }
            }
            if k == 2222 {
                assert_eq!(inline.written().unwrap(), background.written().unwrap());
            }
        }
        drop((cells, inline, background));
        let [cells, inline, background] = paths.map(|p| std::fs::read_to_string(p).unwrap());
        assert_eq!(cells.lines().count(), 1 + 4000 + 5 * 2);
        same_text(&inline, &cells);
        same_text(&background, &cells);
    }

    #[test]
    fn a_writer_that_slept_its_longest_still_writes_everything_and_answers_a_flush() {
        // Blocks sent after pauses longer than the writer's longest sleep (so it has backed
        // off to it), a flush while it sleeps, and the end.
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("slow.csv");
        let mut w = CsvWriter::create(&path, &["i", "x", "c"])
            .unwrap()
            .in_background()
            .unwrap();
        let pause = Duration::from_secs_f64(4.0 * POLL_S.1);
        let per_block = (BLOCK_CELLS / 3) as i64;
        for k in 0..3 {
            std::thread::sleep(pause);
            rows(&mut w, k * per_block, (k + 1) * per_block);
        }
        std::thread::sleep(pause);
        let length = w.written().unwrap();
        assert_eq!(length, std::fs::metadata(&path).unwrap().len());
        rows(&mut w, 3 * per_block, 3 * per_block + 10);
        drop(w);
        let want = format!("\"i\",\"x\",\"c\"\n{}", expected(0, 3 * per_block + 10));
        same_text(&std::fs::read_to_string(&path).unwrap(), &want);
    }

    #[test]
    fn a_cut_back_writer_goes_on_where_it_was_cut() {
        for background in [false, true] {
            let dir = tempfile::tempdir().unwrap();
            let path = dir.path().join("a.csv");
            let mut w = CsvWriter::create(&path, &["i", "x", "c"]).unwrap();
            if background {
                w = w.in_background().unwrap();
            }
            rows(&mut w, 0, 100);
            let len = w.written().unwrap();
            rows(&mut w, 100, 5000);
            w.cut_back(len).unwrap();
            rows(&mut w, 100, 200);
            drop(w);
            let text = std::fs::read_to_string(&path).unwrap();
            same_text(&text, &format!("\"i\",\"x\",\"c\"\n{}", expected(0, 200)));
            // A length past the file's end is a checkpoint that does not belong to it.
            let mut w = CsvWriter::reopen(&path).unwrap();
            assert!(matches!(
                w.cut_back(len * 10),
                Err(HarnessError::Checkpoint { .. })
            ));
        }
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn a_failed_write_is_reported_with_the_file() {
        // /dev/full refuses every write with ENOSPC.
        let path = Path::new("/dev/full");
        let file = std::fs::OpenOptions::new().write(true).open(path).unwrap();
        let mut w = CsvWriter {
            path: path.to_path_buf(),
            sink: Sink::Inline(FileSink::new(file)),
        }
        .in_background()
        .unwrap();
        let mut first_error = None;
        for i in 0..100_000 {
            if let Err(e) = w.row([Cell::Int(i), Cell::Real(0.25)]) {
                first_error = Some(e);
                break;
            }
        }
        let e = first_error.unwrap_or_else(|| w.flush().unwrap_err());
        let text = e.to_string();
        assert!(text.starts_with("/dev/full: "), "{text}");
        assert!(matches!(e, HarnessError::Io { .. }));
        // Later calls report it again.
        assert!(w.flush().is_err());
    }
}
