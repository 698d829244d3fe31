"""The native batch master (batch/, built by `cargo xtask montecarlo` and `cargo xtask test`) from
Python: cases in, one record array per case out, with the names and columns of
cosim.closed_loop's, and the same numbers bit for bit (tests/python/test_batch_master.py).

A case is what closed_loop takes: the stop time and step, start values by name for each FMU, and
the disturbance as sinusoids (amplitude, frequency [Hz], phase) per d input, which the master
evaluates as `amplitude * sin(2 pi f t + phase)`, the C library's sin, as study/montecarlo.py's
disturbance_signal does with math.sin."""
import json
import pathlib
import queue
import subprocess
import tempfile
import threading

import numpy as np

import cosim

#: where cargo xtask builds the master on x86_64 Linux (xtask/src/batch.rs), in the repository
#: (relative: this module also runs from a copy on Dask workers)
BUILT = pathlib.Path("target", "x86_64-unknown-linux-gnu", "release", "batch-master")
#: the columns of a record, as closed_loop names them
NAMES = ["time"] + cosim.PLANT_RECORD + cosim.CONTROLLER_RECORD + cosim.CONTROLLER_RECORD_INT
#: the plant's inputs the sinusoids feed, in order (closed_loop's d_in)
DISTURBANCE_INPUTS = ["d1", "d2", "d3"]
WIRING = dict(plant_to_controller=cosim.PLANT_TO_CONTROLLER, controller_to_plant=cosim.CONTROLLER_TO_PLANT,
              plant_record=cosim.PLANT_RECORD, controller_record=cosim.CONTROLLER_RECORD,
              controller_record_int=cosim.CONTROLLER_RECORD_INT, disturbance_inputs=DISTURBANCE_INPUTS)


def case(stop_time, step, plant_start=None, controller_start=None, sinusoids=None):
    """One case of a job (closed_loop's arguments): `sinusoids` is [(amplitude, frequency, phase)]
    per disturbance input, or None for none (the d inputs are then never set)."""
    return dict(stop_time=float(stop_time), step=float(step),
                plant_start=[[k, v] for k, v in (plant_start or {}).items()],
                controller_start=[[k, v] for k, v in (controller_start or {}).items()],
                sinusoids=None if sinusoids is None else [[float(x) for x in s] for s in sinusoids])


class Refused(RuntimeError):
    """The master refused the job (a name the FMUs lack, a bad step, ...): nothing ran."""


def _read(stream, n_cases, out):
    """Reads the master's stream into the queue `out`: (index, records, header) per case, then
    None; an exception instead if the stream breaks off. A thread of its own, so that the master
    never waits on a pipe while the caller computes."""
    try:
        for _ in range(n_cases):
            line = stream.readline()
            if not line:
                break
            header = json.loads(line)
            n = header["rows"] * header["cols"] * 8
            data = stream.read(n)
            if len(data) != n:
                raise RuntimeError(f"batch-master: the stream ended inside case {header['case']}")
            records = None
            if header["error"] is None:
                if header["cols"] != len(NAMES):
                    raise RuntimeError(f"batch-master: {header['cols']} columns, expected {len(NAMES)}")
                rows = np.frombuffer(data, dtype="<f8").reshape(header["rows"], header["cols"])
                records = np.rec.fromarrays(rows.T, names=NAMES)
            out.put((header["case"], records, header))
        out.put(None)
    except BaseException as e:  # noqa: BLE001 (handed to the caller's thread)
        out.put(e)


def run(binary, plant_fmu, controller_fmu, cases, threads=None):
    """Runs `cases` (from case()) and yields (index, records, header) as each finishes, in the
    order they finish: records is closed_loop's structured array, or None when an FMU refused
    the case (header["error"] says which call and why). header also has fmu_seconds (time in
    the FMUs' functions) and seconds (the case in its worker)."""
    job = json.dumps(dict(plant=str(plant_fmu), controller=str(controller_fmu), wiring=WIRING, cases=cases))
    cmd = [str(binary)] + (["--threads", str(threads)] if threads else [])
    stderr = tempfile.TemporaryFile()  # a file, not a pipe: what the master says cannot block it
    proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=stderr)
    # a few cases read ahead (2 MB each for 10 s at 1 ms): the master's workers keep going
    results = queue.Queue(maxsize=8)
    reader = threading.Thread(target=_read, args=(proc.stdout, len(cases), results), daemon=True)
    try:
        # the master reads the whole job before it writes anything
        proc.stdin.write(job.encode())
        proc.stdin.close()
        reader.start()
        while (item := results.get()) is not None:
            if isinstance(item, BaseException):
                raise item
            yield item
        proc.wait()
        stderr.seek(0)
        err = stderr.read().decode(errors="replace").strip()
        if proc.returncode != 0:
            raise (Refused if proc.returncode == 2 else RuntimeError)(f"batch-master: {err or proc.returncode}")
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        while reader.is_alive():  # unblock it: the pipe is closed by the kill
            try:
                results.get(timeout=0.1)
            except queue.Empty:
                pass
        proc.stdout.close()
        stderr.close()
