"""A raw-socket WebSocket client for the hostile-client tests: it can send exactly the bytes it
wants (a valid handshake, masked frames, or garbage) and reads the server's frames itself."""
import base64
import json
import os
import socket
import struct
import time


class RawWs:
    def __init__(self, port, handshake=True, timeout=30, receive_buffer=0, source=None):
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        if receive_buffer:
            self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, receive_buffer)
        if source:  # another loopback address (127.0.0.0/8): another "host" to the server
            self.sock.bind((source, 0))
        self.sock.settimeout(timeout)
        self.sock.connect(("127.0.0.1", port))
        self.buf = b""
        self.timeout = timeout
        self.response = ""
        if handshake:
            key = base64.b64encode(os.urandom(16)).decode()
            self.send_raw(("GET / HTTP/1.1\r\nHost: localhost\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                           "Sec-WebSocket-Key: %s\r\nSec-WebSocket-Protocol: foxglove.websocket.v1\r\n"
                           "Sec-WebSocket-Version: 13\r\n\r\n" % key).encode())
            self.response = self.read_head()

    def close(self):
        self.sock.close()

    def send_raw(self, data):
        self.sock.sendall(data)

    def _fill(self):
        chunk = self.sock.recv(65536)
        if not chunk:
            raise EOFError("closed by the server")
        self.buf += chunk

    def read_head(self):
        """The server's HTTP response head (the rest stays buffered)."""
        while b"\r\n\r\n" not in self.buf:
            self._fill()
        head, self.buf = self.buf.split(b"\r\n\r\n", 1)
        return head.decode(errors="replace")

    def send_frame(self, opcode, payload, mask=True, fin=True):
        head = bytes([(0x80 if fin else 0) | opcode])
        n = len(payload)
        m = 0x80 if mask else 0
        if n < 126:
            head += bytes([m | n])
        elif n < 65536:
            head += bytes([m | 126]) + struct.pack(">H", n)
        else:
            head += bytes([m | 127]) + struct.pack(">Q", n)
        if mask:
            key = os.urandom(4)
            payload = bytes(b ^ key[i % 4] for i, b in enumerate(payload))
            head += key
        self.send_raw(head + payload)

    def send_json(self, obj):
        self.send_frame(0x1, json.dumps(obj).encode())

    def next_frame(self):
        """(opcode, payload) of the server's next frame; EOFError when it closed the connection."""
        while True:
            if len(self.buf) >= 2:
                n = self.buf[1] & 0x7F
                at = 2
                if n == 126 and len(self.buf) >= 4:
                    n, at = struct.unpack(">H", self.buf[2:4])[0], 4
                elif n == 127 and len(self.buf) >= 10:
                    n, at = struct.unpack(">Q", self.buf[2:10])[0], 10
                if (self.buf[1] & 0x7F) < 126 or at > 2:
                    if len(self.buf) >= at + n:
                        op, payload = self.buf[0] & 0x0F, self.buf[at:at + n]
                        self.buf = self.buf[at + n:]
                        return op, payload
            self._fill()

    def wait_for(self, predicate, timeout=None):
        """The first frame for which predicate(opcode, payload) holds, or None (timeout or closed)."""
        end = time.monotonic() + (timeout or self.timeout)
        try:
            while time.monotonic() < end:
                op, payload = self.next_frame()
                if predicate(op, payload):
                    return op, payload
        except (EOFError, ConnectionError, socket.timeout):
            return None
        return None

    def closed_by_server(self):
        try:
            while True:
                self.next_frame()
        except (EOFError, ConnectionError):
            return True
        except socket.timeout:
            return False


def is_text_op(name):
    def pred(op, payload):
        if op != 0x1:
            return False
        return json.loads(payload).get("op") == name
    return pred


def close_code(frame):
    if frame is None or frame[0] != 0x8 or len(frame[1]) < 2:
        return None
    return struct.unpack(">H", frame[1][:2])[0]
