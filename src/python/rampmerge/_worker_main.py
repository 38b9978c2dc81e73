"""The entry point of a worker process: ``python3 -m rampmerge._worker_main FD`` (see _worker)."""
import sys
from multiprocessing.connection import Connection

from rampmerge._worker import serve

if __name__ == "__main__":
    serve(Connection(int(sys.argv[1])))
