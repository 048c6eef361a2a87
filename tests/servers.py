"""Services the tests start on 127.0.0.1 and stop: an MLflow server, and a proxy in front of it that can fail."""

from __future__ import annotations

import contextlib
import io
import os
import shutil
import socket
import subprocess
import sys
import threading
import time
import urllib.error
import urllib.request
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_healthy(uri: str, process: subprocess.Popen | None = None, timeout_s: float = 90.0) -> None:
    deadline = time.time() + timeout_s
    while True:
        try:
            with urllib.request.urlopen(f"{uri}/health", timeout=2) as reply:
                if reply.status == 200:
                    return
        except OSError:
            pass
        if time.time() > deadline or (process is not None and process.poll() is not None):
            raise RuntimeError(f"{uri} did not start")
        time.sleep(0.5)


def empty_store(uri: str) -> str:
    """``uri``, with an empty MLflow store put at its sqlite file first when there is none (``pipeline.store``:
    a copy of the test session's empty store), so that a job's output is only its own."""
    from pipeline import store

    db = store.sqlite_file(uri)
    if db is not None and not db.exists():
        db.parent.mkdir(parents=True, exist_ok=True)
        with contextlib.redirect_stdout(io.StringIO()):  # its "making the tracking store" line
            store.ready(uri)
    return uri


class MlflowServer:
    """``mlflow server`` on a free port of 127.0.0.1 with ``backend`` (a store URI) and an artifact folder."""

    def __init__(self, backend: str, artifacts, *, workers: int = 1, user: str | None = None):
        self.backend, self.artifacts, self.workers, self.user = backend, artifacts, workers, user
        self.port = free_port()
        self.uri = f"http://127.0.0.1:{self.port}"
        self.process = None

    def start(self) -> "MlflowServer":
        env = {**os.environ, "MLFLOW_SERVER_ENABLE_JOB_EXECUTION": "false"}
        env.pop("MLFLOW_TRACKING_URI", None)
        cmd = [sys.executable, "-m", "mlflow", "server", "--host", "127.0.0.1", "--port", str(self.port)]
        cmd += ["--workers", str(self.workers), "--backend-store-uri", empty_store(self.backend)]
        cmd += ["--artifacts-destination", self.artifacts.as_uri()]
        self.artifacts.mkdir(parents=True, exist_ok=True)
        self.log = self.artifacts.parent / f"mlflow-server-{self.port}.log"
        with open(self.log, "ab") as log:
            self.process = subprocess.Popen(cmd, env=env, stdout=log, stderr=log, start_new_session=True)
        try:
            wait_healthy(self.uri, self.process)
        except RuntimeError:
            self.stop()
            raise RuntimeError(f"mlflow server did not start: {self.log.read_text()[-2000:]}") from None
        return self

    def stop(self) -> None:
        if self.process is None:
            return
        self.process.terminate()
        try:
            self.process.wait(timeout=20)
        except subprocess.TimeoutExpired:
            self.process.kill()
        self.process = None

    def __enter__(self):
        return self.start()

    def __exit__(self, *exc):
        self.stop()


class FailingProxy:
    """Forwards HTTP to ``target``; once ``fail_after`` (a path fragment) has been seen once, answers every
    later request with 503 until :meth:`heal`: a tracking server that breaks in the middle of a job."""

    def __init__(self, target: str, fail_after: str):
        self.target, self.fail_after, self.broken, self.seen = target, fail_after, False, 0
        proxy = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, *args):
                pass

            def _forward(self):
                if proxy.broken:
                    self.send_response(503)
                    self.end_headers()
                    return
                body = self.rfile.read(int(self.headers.get("Content-Length") or 0)) or None
                headers = {k: v for k, v in self.headers.items() if k.lower() not in ("host", "content-length")}
                request = urllib.request.Request(proxy.target + self.path, body, headers, method=self.command)
                try:
                    with urllib.request.urlopen(request, timeout=30) as reply:
                        status, reply_headers, data = reply.status, reply.headers, reply.read()
                except urllib.error.HTTPError as error:
                    status, reply_headers, data = error.code, error.headers, error.read()
                if proxy.fail_after in self.path:
                    proxy.seen += 1
                    proxy.broken = True
                self.send_response(status)
                for k, v in reply_headers.items():
                    if k.lower() not in ("transfer-encoding", "connection", "content-length"):
                        self.send_header(k, v)
                self.send_header("Content-Length", str(len(data)))
                self.end_headers()
                self.wfile.write(data)

            do_GET = do_POST = do_PUT = do_DELETE = do_PATCH = _forward

        self.server = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.uri = f"http://127.0.0.1:{self.server.server_address[1]}"
        self.thread = threading.Thread(target=self.server.serve_forever, daemon=True)

    def heal(self) -> None:
        self.broken, self.fail_after = False, "\0never"

    def __enter__(self):
        self.thread.start()
        return self

    def __exit__(self, *exc):
        self.server.shutdown()
        self.server.server_close()


class Postgres:
    """A throw-away PostgreSQL server (Debian's) on a free port of 127.0.0.1, with one database ``mlflow``.

    PostgreSQL refuses to run as root: as root (CI) its programs run as the ``postgres`` user the package
    creates, in a folder of /tmp that user owns (pytest's own folders are private to root).
    """

    def __init__(self):
        import glob
        import tempfile

        found = sorted(glob.glob("/usr/lib/postgresql/*/bin/initdb"))
        if not found:
            raise RuntimeError("PostgreSQL is not installed (Debian: apt-get install postgresql)")
        self.bin = os.path.dirname(found[-1])
        self.port = free_port()
        self.root = tempfile.mkdtemp(prefix="pg-")
        self.data = os.path.join(self.root, "data")
        self.as_root = os.geteuid() == 0
        if self.as_root:
            import shutil

            shutil.chown(self.root, "postgres", "postgres")
        self.uri = f"postgresql://postgres@127.0.0.1:{self.port}/mlflow"

    def _run(self, *cmd):
        prefix = ["runuser", "-u", "postgres", "--"] if self.as_root else []
        return subprocess.run([*prefix, *cmd], check=True, capture_output=True, text=True, timeout=120)

    def start(self) -> "Postgres":
        self._run(f"{self.bin}/initdb", "-D", self.data, "-A", "trust", "-U", "postgres", "--no-sync")
        options = f"-p {self.port} -h 127.0.0.1 -k {self.root} -c fsync=off"
        self._run(f"{self.bin}/pg_ctl", "-D", self.data, "-o", options, "-l", f"{self.root}/log", "-w", "start")
        self._run(f"{self.bin}/createdb", "-h", "127.0.0.1", "-p", str(self.port), "-U", "postgres", "mlflow")
        return self

    def stop(self) -> None:
        try:
            self._run(f"{self.bin}/pg_ctl", "-D", self.data, "-m", "fast", "-w", "stop")
        finally:
            shutil.rmtree(self.root, ignore_errors=True)

    def __enter__(self):
        return self.start()

    def __exit__(self, *exc):
        self.stop()
