#include "wire/channel_credentials.h"

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "proto/message_limits.h"

namespace siloflow::wire {

std::shared_ptr<grpc::ChannelCredentials> channel_credentials(const std::string& tls_ca) {
  if (tls_ca.empty()) return grpc::InsecureChannelCredentials();
  grpc::SslCredentialsOptions ssl;
  if (tls_ca != "system") {
    std::ifstream in(tls_ca);
    std::ostringstream pem;
    pem << in.rdbuf();
    if (!in || pem.str().empty()) {
      throw std::runtime_error("cannot read the TLS certificate authority file " + tls_ca);
    }
    ssl.pem_root_certs = pem.str();
  }
  return grpc::SslCredentials(ssl);
}

std::shared_ptr<grpc::Channel> open_channel(const std::string& address, const std::string& tls_ca) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(kMaxMessageBytes);
  args.SetMaxSendMessageSize(kMaxMessageBytes);
  return grpc::CreateCustomChannel(address, channel_credentials(tls_ca), args);
}

}  // namespace siloflow::wire
