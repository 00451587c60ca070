#include "hardware/go2/dds.h"

#include <net/if.h>

#include <map>
#include <mutex>

#include "backend/base/error.h"

namespace s2c::go2 {
namespace {

struct DomainEntry {
  dds_entity_t domain = 0;
  std::string iface;
  int users = 0;
};
std::mutex g_mu;
std::map<int, DomainEntry> g_domains;

}  // namespace

dds_return_t dds_check(dds_return_t rc, const std::string& what) {
  if (rc < 0) throw std::runtime_error("DDS: " + what + ": " + dds_strretcode(rc));
  return rc;
}

std::string cyclone_config_xml(const std::string& iface) {
  bool ok = !iface.empty() && iface.size() < IFNAMSIZ;
  for (char c : iface)
    ok = ok && ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                c == '_' || c == '-' || c == '.' || c == '@');
  if (!ok)
    throw_input("--iface", "iface", iface,
                "expected a network interface name (letters, digits, _ - . @; under 16 characters)");
  return "<CycloneDDS><Domain Id=\"any\"><General><Interfaces><NetworkInterface name=\"" + iface +
         "\"/></Interfaces></General></Domain></CycloneDDS>";
}

void check_interface(const std::string& iface) {
  cyclone_config_xml(iface);  // the name itself first
  if (if_nametoindex(iface.c_str()) == 0)
    throw_input("--iface", "iface", iface, "no network interface of that name on this machine");
}

DdsParticipant::DdsParticipant(const DdsOptions& o) : opt_(o) {
  if (o.domain < 0 || o.domain > 232)
    throw_input("--domain", "domain", std::to_string(o.domain), "expected a DDS domain id 0..232");
  check_interface(o.iface);
  const std::string xml = cyclone_config_xml(o.iface);
  std::lock_guard<std::mutex> lock(g_mu);
  DomainEntry& e = g_domains[o.domain];
  if (e.users == 0) {
    dds_entity_t d = dds_create_domain(dds_domainid_t(o.domain), xml.c_str());
    if (d < 0) {
      g_domains.erase(o.domain);
      throw std::runtime_error("DDS: cannot create domain " + std::to_string(o.domain) + " on " +
                               o.iface + ": " + dds_strretcode(d) +
                               " (another part of this process created it with other settings?)");
    }
    e.domain = d;
    e.iface = o.iface;
  } else if (e.iface != o.iface) {
    throw_input("--iface", "iface", o.iface,
                "DDS domain " + std::to_string(o.domain) + " is already open on '" + e.iface +
                    "' in this process");
  }
  participant_ = dds_create_participant(dds_domainid_t(o.domain), nullptr, nullptr);
  if (participant_ < 0) {
    const std::string why = dds_strretcode(participant_);
    if (e.users == 0) {
      dds_delete(e.domain);
      g_domains.erase(o.domain);
    }
    throw std::runtime_error("DDS: cannot create a participant in domain " +
                             std::to_string(o.domain) + " on " + o.iface + ": " + why);
  }
  ++e.users;
}

DdsParticipant::~DdsParticipant() {
  dds_delete(participant_);
  std::lock_guard<std::mutex> lock(g_mu);
  auto it = g_domains.find(opt_.domain);
  if (it != g_domains.end() && --it->second.users == 0) {
    dds_delete(it->second.domain);
    g_domains.erase(it);
  }
}

}  // namespace s2c::go2
