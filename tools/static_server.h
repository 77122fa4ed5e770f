#pragma once
// A small HTTP/1.1 server for one folder on the loopback interface, for the viewer: GET and
// HEAD of files under the folder, with the content types browsers need for ES modules and
// glTF; anything else is 404 or 405. A thread per connection, each closed after its response.

#include <functional>
#include <string>

namespace wavelux::tools {

class StaticServer {
  public:
    // Binds 127.0.0.1:`port` (0: a free port). Throws IoError when the port cannot be bound.
    StaticServer(std::string root, int port);
    ~StaticServer();
    StaticServer(const StaticServer&) = delete;
    StaticServer& operator=(const StaticServer&) = delete;

    int port() const { return port_; }
    // Serves requests until `keep_going` returns false (asked about every 200 ms).
    void Run(const std::function<bool()>& keep_going);

  private:
    void Serve(int client);
    std::string root_;
    int socket_ = -1;
    int port_ = 0;
};

}  // namespace wavelux::tools
