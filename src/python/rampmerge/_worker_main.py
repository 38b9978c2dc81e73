"""The entry point of a worker process: ``python3 -m rampmerge._worker_main FD`` (see _worker)."""
import signal
import sys
from multiprocessing.connection import Connection

from rampmerge._worker import serve

if __name__ == "__main__":
    # Ctrl-C in a terminal reaches the whole process group; the caller owns it (it closes the
    # socket, and the worker exits on that), so an interrupt here would only break the protocol
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    serve(Connection(int(sys.argv[1])))
