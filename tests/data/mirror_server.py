#!/usr/bin/env python3
"""A data mirror on 127.0.0.1 for tests/data/fetch_data_test.sh.

  mirror_server.py FOLDER PORT_FILE LOG_FILE [--cut NAME=BYTES] [--cut-every NAME=BYTES]

Serves the files of FOLDER over HTTP/1.1 with byte ranges ("Range: bytes=N-"), as a publisher's
server does, on a free port that it writes to PORT_FILE. LOG_FILE gets one line per request:
the path and its Range header ("-" without one).

Faults, as a network has them:
  --cut NAME=BYTES        the first response for NAME stops after BYTES bytes of its body and
                          the connection closes (the headers announce the whole length)
  --cut-every NAME=BYTES  every response for NAME stops after BYTES bytes of its body
"""
import http.server
import os
import re
import sys


def parse_faults(args):
    cut_once, cut_every = {}, {}
    i = 0
    while i < len(args):
        kind, spec = args[i], args[i + 1]
        name, count = spec.split("=")
        (cut_once if kind == "--cut" else cut_every)[name] = int(count)
        i += 2
    return cut_once, cut_every


def main():
    folder, port_file, log_file = sys.argv[1:4]
    cut_once, cut_every = parse_faults(sys.argv[4:])
    log = open(log_file, "a", buffering=1)

    class Handler(http.server.BaseHTTPRequestHandler):
        protocol_version = "HTTP/1.1"

        def log_message(self, *args):  # the request log is LOG_FILE's
            pass

        def do_GET(self):
            name = self.path.lstrip("/")
            log.write("%s %s\n" % (name, self.headers.get("Range", "-")))
            path = os.path.join(folder, name)
            if "/" in name or not os.path.isfile(path):
                self.send_error(404)
                return
            data = open(path, "rb").read()
            start = 0
            ranged = re.fullmatch(r"bytes=(\d+)-", self.headers.get("Range", ""))
            if ranged:
                start = int(ranged.group(1))
                if start >= len(data):
                    self.send_response(416)
                    self.send_header("Content-Range", "bytes */%d" % len(data))
                    self.send_header("Content-Length", "0")
                    self.end_headers()
                    return
                self.send_response(206)
                self.send_header("Content-Range", "bytes %d-%d/%d" % (start, len(data) - 1, len(data)))
            else:
                self.send_response(200)
            body = data[start:]
            self.send_header("Content-Length", str(len(body)))
            self.send_header("Accept-Ranges", "bytes")
            self.end_headers()
            limit = len(body)
            if name in cut_once:
                limit = min(limit, cut_once.pop(name))
            if name in cut_every:
                limit = min(limit, cut_every[name])
            self.wfile.write(body[:limit])
            if limit < len(body):
                self.wfile.flush()
                self.close_connection = True

    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Handler)
    with open(port_file + ".tmp", "w") as f:
        f.write(str(server.server_address[1]))
    os.rename(port_file + ".tmp", port_file)
    server.serve_forever()


if __name__ == "__main__":
    main()
