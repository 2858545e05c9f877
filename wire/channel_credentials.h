// How the CLI and the workers reach siloflowd: in the clear, or over TLS trusting either the
// system's certificate authorities or one PEM file (a lab's own CA or self-signed certificate).
#pragma once

#include <grpcpp/grpcpp.h>

#include <memory>
#include <string>

namespace siloflow::wire {

// tls_ca: empty for plain text, "system" for the system's roots, else a PEM file's path.
// Throws std::runtime_error naming the file when it cannot be read.
std::shared_ptr<grpc::ChannelCredentials> channel_credentials(const std::string& tls_ca);

// A channel with room for checkpoints (kMaxMessageBytes each way).
std::shared_ptr<grpc::Channel> open_channel(const std::string& address, const std::string& tls_ca);

}  // namespace siloflow::wire
