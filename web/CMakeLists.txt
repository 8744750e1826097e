# HTTP/WebSocket server and viewer (issue: browser viewer).
