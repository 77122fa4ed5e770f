#include "static_server.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

#include "util/error.h"

namespace wavelux::tools {
namespace {

std::string ContentType(const std::filesystem::path& path) {
    const std::string ext = path.extension().string();
    if (ext == ".html") return "text/html; charset=utf-8";
    if (ext == ".js" || ext == ".mjs") return "text/javascript; charset=utf-8";
    if (ext == ".json") return "application/json";
    if (ext == ".glb") return "model/gltf-binary";
    if (ext == ".png") return "image/png";
    if (ext == ".css") return "text/css";
    return "application/octet-stream";
}

void SendAll(int fd, const std::string& data) {
    std::size_t sent = 0;
    while (sent < data.size()) {
        const ssize_t n = ::send(fd, data.data() + sent, data.size() - sent, MSG_NOSIGNAL);
        if (n <= 0) return;  // the client went away
        sent += std::size_t(n);
    }
}

std::string Response(int status, const std::string& reason, const std::string& type,
                     const std::string& body, bool head) {
    std::ostringstream out;
    out << "HTTP/1.1 " << status << ' ' << reason << "\r\nContent-Type: " << type
        << "\r\nContent-Length: " << body.size()
        << "\r\nCache-Control: no-store\r\nConnection: close\r\n\r\n";
    if (!head) out << body;
    return out.str();
}

}  // namespace

StaticServer::StaticServer(std::string root, int port) : root_(std::move(root)) {
    socket_ = ::socket(AF_INET, SOCK_STREAM, 0);
    if (socket_ < 0)
        throw IoError("127.0.0.1", std::string("cannot open a socket: ") + std::strerror(errno));
    const int yes = 1;
    ::setsockopt(socket_, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(std::uint16_t(port));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::bind(socket_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
        ::listen(socket_, 16) != 0) {
        const std::string why = std::strerror(errno);
        ::close(socket_);
        throw IoError("127.0.0.1:" + std::to_string(port), "cannot serve on this port: " + why);
    }
    socklen_t len = sizeof addr;
    ::getsockname(socket_, reinterpret_cast<sockaddr*>(&addr), &len);
    port_ = ntohs(addr.sin_port);
}

StaticServer::~StaticServer() {
    if (socket_ >= 0) ::close(socket_);
}

void StaticServer::Run(const std::function<bool()>& keep_going) {
    // A thread per connection: a browser's idle preconnected socket must not hold up the
    // requests on its other connections.
    std::vector<std::thread> connections;
    while (keep_going()) {
        pollfd p{socket_, POLLIN, 0};
        if (::poll(&p, 1, 200) <= 0) continue;
        const int client = ::accept(socket_, nullptr, nullptr);
        if (client < 0) continue;
        connections.emplace_back([this, client] {
            Serve(client);
            ::shutdown(client, SHUT_WR);
            ::close(client);
        });
    }
    for (std::thread& t : connections) t.join();
}

void StaticServer::Serve(int client) {
    std::string request;
    char buf[4096];
    while (request.find("\r\n\r\n") == std::string::npos && request.size() < 65536) {
        pollfd p{client, POLLIN, 0};
        if (::poll(&p, 1, 5000) <= 0) return;
        const ssize_t n = ::recv(client, buf, sizeof buf, 0);
        if (n <= 0) return;
        request.append(buf, std::size_t(n));
    }
    std::istringstream line(request.substr(0, request.find("\r\n")));
    std::string method, target;
    line >> method >> target;
    const bool head = method == "HEAD";
    if (method != "GET" && !head) {
        SendAll(client, Response(405, "Method Not Allowed", "text/plain", "GET only\n", false));
        return;
    }
    target = target.substr(0, target.find_first_of("?#"));
    if (target.empty() || target.back() == '/') target += "index.html";
    // Only plain relative paths under the root: no "..", no percent-escapes.
    const std::filesystem::path rel = std::filesystem::path(target).relative_path();
    bool safe = target.front() == '/' && target.find('%') == std::string::npos;
    for (const auto& part : rel) safe = safe && part != ".." && part != ".";
    const std::filesystem::path file = std::filesystem::path(root_) / rel;
    std::error_code ec;
    if (!safe || !std::filesystem::is_regular_file(file, ec)) {
        SendAll(client, Response(404, "Not Found", "text/plain", "not found\n", head));
        return;
    }
    std::ifstream in(file, std::ios::binary);
    std::ostringstream body;
    body << in.rdbuf();
    SendAll(client, Response(200, "OK", ContentType(file), body.str(), head));
}

}  // namespace wavelux::tools
