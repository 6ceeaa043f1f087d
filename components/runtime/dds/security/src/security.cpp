#include "sbnav/runtime/dds/security/security.hpp"

#include <fastrtps/config.h>
#include <fnmatch.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>
#include <tinyxml2.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <memory>
#include <sstream>

namespace sbnav::runtime::dds::security {
namespace {

namespace fs = std::filesystem;

template <class T, void (*F)(T*)>
struct Deleter {
  void operator()(T* p) const { F(p); }
};
using Bio = std::unique_ptr<BIO, Deleter<BIO, BIO_free_all>>;
using Cert = std::unique_ptr<X509, Deleter<X509, X509_free>>;
using Key = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>>;
using Store = std::unique_ptr<X509_STORE, Deleter<X509_STORE, X509_STORE_free>>;
using StoreCtx = std::unique_ptr<X509_STORE_CTX, Deleter<X509_STORE_CTX, X509_STORE_CTX_free>>;
using Pkcs7 = std::unique_ptr<PKCS7, Deleter<PKCS7, PKCS7_free>>;

// Fast DDS prints subjects with these flags before comparing them with subject_name.
constexpr unsigned long kRfc2253 = XN_FLAG_RFC2253 & ~ASN1_STRFLGS_ESC_MSB;

std::string openssl_error() {
  const unsigned long e = ERR_get_error();
  ERR_clear_error();
  if (e == 0) return "no OpenSSL detail";
  char buf[256];
  ERR_error_string_n(e, buf, sizeof buf);
  return buf;
}

std::string bio_text(BIO* b) {
  char* data = nullptr;
  const long n = BIO_get_mem_data(b, &data);
  return n > 0 ? std::string(data, static_cast<std::size_t>(n)) : std::string();
}

std::string name_text(const X509_NAME* name) {
  Bio b(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(b.get(), name, 0, kRfc2253);
  return bio_text(b.get());
}

std::string time_text(const ASN1_TIME* t) {
  Bio b(BIO_new(BIO_s_mem()));
  ASN1_TIME_print(b.get(), t);
  return bio_text(b.get());
}

// Never asks for a password on the terminal: sbnav's keys are not encrypted.
int no_password(char*, int, int, void*) { return 0; }

// "" when `path` can be read, else why not.
std::string unreadable(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return std::strerror(errno);
  std::fclose(f);
  return {};
}

Cert read_cert(const std::string& path) {
  Bio b(BIO_new_file(path.c_str(), "r"));
  if (!b) return nullptr;
  return Cert(PEM_read_bio_X509(b.get(), nullptr, no_password, nullptr));
}

// Validity of a certificate now; "" when valid.
std::string validity_problem(const std::string& what, const std::string& path, const X509* c) {
  if (X509_cmp_current_time(X509_get0_notAfter(c)) < 0)
    return what + " " + path + " expired on " + time_text(X509_get0_notAfter(c));
  if (X509_cmp_current_time(X509_get0_notBefore(c)) > 0)
    return what + " " + path + " is not valid before " + time_text(X509_get0_notBefore(c)) +
           " (is this host's clock right?)";
  return {};
}

std::vector<std::string> split_rdns(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  auto push = [&] {
    const auto b = cur.find_first_not_of(' ');
    const auto e = cur.find_last_not_of(' ');
    out.push_back(b == std::string::npos ? std::string() : cur.substr(b, e - b + 1));
    cur.clear();
  };
  for (char ch : s) {
    if (ch == ',') {
      push();
    } else {
      cur += ch;
    }
  }
  push();
  return out;
}

struct DomainSet {
  std::vector<std::pair<long, long>> ranges;
  bool contains(long d) const {
    return std::any_of(ranges.begin(), ranges.end(),
                       [d](const auto& r) { return r.first <= d && d <= r.second; });
  }
};

long to_long(const char* text, long fallback) {
  if (!text) return fallback;
  char* end = nullptr;
  const long v = std::strtol(text, &end, 10);
  return (end == text) ? fallback : v;
}

DomainSet domains_of(const tinyxml2::XMLElement* domains) {
  DomainSet set;
  if (!domains) return set;
  for (auto* e = domains->FirstChildElement(); e; e = e->NextSiblingElement()) {
    if (std::strcmp(e->Name(), "id") == 0) {
      const long id = to_long(e->GetText(), -1);
      set.ranges.push_back({id, id});
    } else if (std::strcmp(e->Name(), "id_range") == 0) {
      const auto* lo = e->FirstChildElement("min");
      const auto* hi = e->FirstChildElement("max");
      set.ranges.push_back({lo ? to_long(lo->GetText(), 0) : 0,
                            hi ? to_long(hi->GetText(), 0) : std::numeric_limits<long>::max()});
    }
  }
  return set;
}

// Local time, as Fast DDS reads a grant's validity.
std::optional<std::time_t> xml_time(const tinyxml2::XMLElement* e) {
  if (!e || !e->GetText()) return std::nullopt;
  std::tm tm{};
  std::istringstream in(e->GetText());
  in >> std::get_time(&tm, "%Y-%m-%dT%T");
  if (in.fail()) return std::nullopt;
  tm.tm_isdst = -1;
  return std::mktime(&tm);
}

// The signed document's content if `path` is S/MIME signed by `ca`, else the problem.
struct Signed {
  std::string text;
  std::string problem;
};
Signed verify_signed(const std::string& what, const std::string& path, X509* ca,
                     const std::string& ca_path) {
  Bio in(BIO_new_file(path.c_str(), "r"));
  if (!in) return {"", "cannot open " + what + " " + path};
  BIO* indata = nullptr;
  Pkcs7 p7(SMIME_read_PKCS7(in.get(), &indata));
  Bio content(indata);
  if (!p7)
    return {"", what + " " + path +
                    " is not S/MIME (sign it with openssl smime -sign -text): " + openssl_error()};
  Store store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), ca);
  Bio out(BIO_new(BIO_s_mem()));
  if (PKCS7_verify(p7.get(), nullptr, store.get(), content.get(), out.get(), PKCS7_TEXT) != 1)
    return {"", what + " " + path + " is not signed by the permissions CA " + ca_path +
                    " or was changed after signing: " + openssl_error()};
  return {bio_text(out.get()), ""};
}

void check_governance(const Identity& id, const std::string& text, int domain,
                      std::vector<std::string>& findings) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(text.data(), text.size()) != tinyxml2::XML_SUCCESS) {
    findings.push_back("governance " + id.governance + " is not valid XML: " + doc.ErrorStr());
    return;
  }
  const auto* rules = doc.FirstChildElement("dds");
  rules = rules ? rules->FirstChildElement("domain_access_rules") : nullptr;
  if (!rules) {
    findings.push_back("governance " + id.governance + " has no <dds><domain_access_rules>");
    return;
  }
  for (auto* r = rules->FirstChildElement("domain_rule"); r;
       r = r->NextSiblingElement("domain_rule"))
    if (domains_of(r->FirstChildElement("domains")).contains(domain)) return;
  findings.push_back("governance " + id.governance + " has no domain_rule for domain " +
                     std::to_string(domain) + " (SBNAV_DOMAIN; make-security --domain)");
}

void check_permissions(const Identity& id, const std::string& text, const std::string& subject,
                       int domain, std::vector<std::string>& findings) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(text.data(), text.size()) != tinyxml2::XML_SUCCESS) {
    findings.push_back("permissions " + id.permissions + " is not valid XML: " + doc.ErrorStr());
    return;
  }
  const auto* perms = doc.FirstChildElement("dds");
  perms = perms ? perms->FirstChildElement("permissions") : nullptr;
  if (!perms) {
    findings.push_back("permissions " + id.permissions + " has no <dds><permissions>");
    return;
  }
  const auto want = split_rdns(subject);
  auto sorted_want = want;
  std::sort(sorted_want.begin(), sorted_want.end());
  std::vector<std::string> seen, invalid;
  for (auto* g = perms->FirstChildElement("grant"); g; g = g->NextSiblingElement("grant")) {
    const char* grant_name = g->Attribute("name");
    const std::string label = std::string("grant '") + (grant_name ? grant_name : "?") + "'";
    const auto* sn = g->FirstChildElement("subject_name");
    const std::string sn_text = sn && sn->GetText() ? sn->GetText() : "";
    const auto have = split_rdns(sn_text);
    if (have != want) {
      auto sorted_have = have;
      std::sort(sorted_have.begin(), sorted_have.end());
      if (sorted_have == sorted_want)
        findings.push_back(label + " in " + id.permissions + " has subject_name '" + sn_text +
                           "': the certificate's attributes in another order; Fast DDS compares"
                           " them in RFC 2253 order: '" +
                           subject + "'");
      seen.push_back(sn_text);
      continue;
    }
    // Fast DDS uses the first grant with this subject that is valid now.
    const auto* validity = g->FirstChildElement("validity");
    const auto from = xml_time(validity ? validity->FirstChildElement("not_before") : nullptr);
    const auto to = xml_time(validity ? validity->FirstChildElement("not_after") : nullptr);
    const std::time_t now = std::time(nullptr);
    if (!from || !to) {
      invalid.push_back(label + " in " + id.permissions +
                        " lacks a validity with not_before and not_after (YYYY-MM-DDThh:mm:ss)");
      continue;
    }
    if (now < *from || now > *to) {
      invalid.push_back(label + " for " + subject + " in " + id.permissions + " is valid from " +
                        validity->FirstChildElement("not_before")->GetText() + " to " +
                        validity->FirstChildElement("not_after")->GetText() +
                        " (local time), not now");
      continue;
    }
    bool allows_domain = false;
    for (auto* r = g->FirstChildElement("allow_rule"); r; r = r->NextSiblingElement("allow_rule"))
      allows_domain = allows_domain || domains_of(r->FirstChildElement("domains")).contains(domain);
    if (!allows_domain)
      findings.push_back(label + " in " + id.permissions + " has no allow_rule for domain " +
                         std::to_string(domain));
    return;
  }
  if (!invalid.empty()) {
    findings.insert(findings.end(), invalid.begin(), invalid.end());
    return;
  }
  if (std::none_of(findings.begin(), findings.end(),
                   [](const std::string& f) { return f.find("another order") != f.npos; })) {
    std::string list;
    for (std::size_t i = 0; i < seen.size() && i < 12; ++i)
      list += (i ? ", '" : "'") + seen[i] + "'";
    findings.push_back("permissions " + id.permissions + " has no grant for subject '" + subject +
                       "' (grants: " + (list.empty() ? "none" : list) + ")");
  }
}

}  // namespace

Identity identity_in(const std::string& dir, const std::string& name) {
  const std::string d = fs::absolute(dir).lexically_normal().string();
  const std::string base = d.empty() || d.back() != '/' ? d + "/" : d;
  Identity id;
  id.name = name;
  id.identity_ca = base + "identity_ca.cert.pem";
  id.certificate = base + "identities/" + name + "/cert.pem";
  id.private_key = base + "identities/" + name + "/key.pem";
  id.permissions_ca = base + "permissions_ca.cert.pem";
  id.governance = base + "governance.smime";
  id.permissions = base + "permissions.smime";
  return id;
}

std::vector<std::string> identities_in(const std::string& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(fs::path(dir) / "identities", ec))
    if (fs::exists(e.path() / "cert.pem", ec)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

Identity select_identity(const std::string& dir, const std::string& forced,
                         const std::string& participant_name) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw SecurityError("security directory '" + dir +
                        "' is not a directory (make one with scripts/make-security)");
  const auto known = identities_in(dir);
  std::string list;
  for (const auto& n : known) list += (list.empty() ? "" : " ") + n;
  if (list.empty()) list = "none";
  if (!forced.empty()) {
    if (!std::count(known.begin(), known.end(), forced))
      throw SecurityError("no DDS-Security identity '" + forced + "' (identities/" + forced +
                          "/cert.pem) in " + dir + "; identities there: " + list);
    return identity_in(dir, forced);
  }
  std::vector<std::string> words;
  for (std::size_t b = 0;;) {
    const auto e = participant_name.find('_', b);
    words.push_back(participant_name.substr(b, e == std::string::npos ? e : e - b));
    if (e == std::string::npos) break;
    b = e + 1;
  }
  for (std::size_t len = words.size(); len > 0; --len)
    for (std::size_t first = 0; first + len <= words.size(); ++first) {
      std::string candidate = words[first];
      for (std::size_t i = first + 1; i < first + len; ++i) candidate += "_" + words[i];
      if (std::count(known.begin(), known.end(), candidate)) return identity_in(dir, candidate);
    }
  throw SecurityError("no DDS-Security identity for participant '" + participant_name + "' in " +
                      dir + " (identities there: " + list +
                      "); set SBNAV_SECURITY_IDENTITY or add the component to make-security");
}

std::optional<Identity> identity_from_env(const std::string& participant_name) {
  const char* dir = std::getenv("SBNAV_SECURITY_DIR");
  if (!dir || !*dir) return std::nullopt;
  const char* forced = std::getenv("SBNAV_SECURITY_IDENTITY");
  try {
    return select_identity(dir, forced ? forced : "", participant_name);
  } catch (const SecurityError& e) {
    throw SecurityError(
        std::string("SBNAV_SECURITY_DIR=") + dir +
        (forced && *forced ? std::string(" SBNAV_SECURITY_IDENTITY=") + forced : "") + ": " +
        e.what());
  }
}

void add_properties(const Identity& id, eprosima::fastdds::dds::DomainParticipantQos& qos) {
#if !HAVE_SECURITY
  (void)id;
  (void)qos;
  throw SecurityError("this Fast DDS is built without DDS-Security (-DSECURITY=ON)");
#else
  auto& props = qos.properties().properties();
  auto set = [&](const std::string& name, const std::string& value) {
    auto it =
        std::find_if(props.begin(), props.end(), [&](const auto& p) { return p.name() == name; });
    if (it != props.end()) {
      it->value(value);
    } else {
      props.emplace_back(name, value);
    }
  };
  const std::string pki = "dds.sec.auth.builtin.PKI-DH.";
  const std::string ac = "dds.sec.access.builtin.Access-Permissions.";
  set("dds.sec.auth.plugin", "builtin.PKI-DH");
  set(pki + "identity_ca", "file://" + id.identity_ca);
  set(pki + "identity_certificate", "file://" + id.certificate);
  set(pki + "private_key", "file://" + id.private_key);
  set("dds.sec.access.plugin", "builtin.Access-Permissions");
  set(ac + "permissions_ca", "file://" + id.permissions_ca);
  set(ac + "governance", "file://" + id.governance);
  set(ac + "permissions", "file://" + id.permissions);
  set("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
#endif
}

std::string certificate_subject(const std::string& certificate_file) {
  Cert c = read_cert(certificate_file);
  if (!c) throw SecurityError(certificate_file + " is not a PEM certificate: " + openssl_error());
  return name_text(X509_get_subject_name(c.get()));
}

namespace {

// What diagnose() finds, and the verified documents and the subject for further questions.
struct Checked {
  std::vector<std::string> findings;
  std::string governance, permissions, subject;
};

Checked check_all(const Identity& id, int domain) {
  Checked out;
  auto& findings = out.findings;
  const std::pair<const char*, const std::string*> files[] = {
      {"identity CA", &id.identity_ca}, {"certificate", &id.certificate},
      {"private key", &id.private_key}, {"permissions CA", &id.permissions_ca},
      {"governance", &id.governance},   {"permissions", &id.permissions}};
  for (const auto& [what, path] : files) {
    const std::string why = unreadable(*path);
    if (!why.empty())
      findings.push_back(std::string("cannot read ") + what + " " + *path + ": " + why);
  }
  if (!findings.empty()) return out;

  Cert ca = read_cert(id.identity_ca);
  Cert cert = read_cert(id.certificate);
  Cert pca = read_cert(id.permissions_ca);
  if (!ca) findings.push_back("identity CA " + id.identity_ca + " is not a PEM certificate");
  if (!cert) findings.push_back("certificate " + id.certificate + " is not a PEM certificate");
  if (!pca) findings.push_back("permissions CA " + id.permissions_ca + " is not a PEM certificate");
  ERR_clear_error();
  if (ca) {
    auto p = validity_problem("identity CA", id.identity_ca, ca.get());
    if (!p.empty()) findings.push_back(p);
  }
  if (pca) {
    auto p = validity_problem("permissions CA", id.permissions_ca, pca.get());
    if (!p.empty()) findings.push_back(p);
  }
  if (cert) {
    auto p = validity_problem("certificate", id.certificate, cert.get());
    if (!p.empty()) findings.push_back(p);
  }
  if (ca && cert) {
    Store store(X509_STORE_new());
    X509_STORE_add_cert(store.get(), ca.get());
    StoreCtx ctx(X509_STORE_CTX_new());
    X509_STORE_CTX_init(ctx.get(), store.get(), cert.get(), nullptr);
    X509_STORE_CTX_set_flags(ctx.get(), X509_V_FLAG_CHECK_SS_SIGNATURE | X509_V_FLAG_POLICY_CHECK);
    if (X509_verify_cert(ctx.get()) != 1) {
      const int err = X509_STORE_CTX_get_error(ctx.get());
      if (err != X509_V_ERR_CERT_HAS_EXPIRED && err != X509_V_ERR_CERT_NOT_YET_VALID)
        findings.push_back("certificate " + id.certificate + " (issuer '" +
                           name_text(X509_get_issuer_name(cert.get())) +
                           "') does not verify against the identity CA " + id.identity_ca + " ('" +
                           name_text(X509_get_subject_name(ca.get())) +
                           "'): " + X509_verify_cert_error_string(err) + " (wrong CA?)");
    }
    ERR_clear_error();
  }
  if (cert) {
    Bio b(BIO_new_file(id.private_key.c_str(), "r"));
    Key key(b ? PEM_read_bio_PrivateKey(b.get(), nullptr, no_password, nullptr) : nullptr);
    if (!key) {
      findings.push_back("private key " + id.private_key +
                         " is not an unencrypted PEM key: " + openssl_error());
    } else if (X509_check_private_key(cert.get(), key.get()) != 1) {
      findings.push_back("private key " + id.private_key + " does not belong to the certificate " +
                         id.certificate);
    }
    ERR_clear_error();
  }
  if (cert) out.subject = name_text(X509_get_subject_name(cert.get()));
  if (!pca) return out;
  const Signed gov = verify_signed("governance", id.governance, pca.get(), id.permissions_ca);
  if (!gov.problem.empty()) {
    findings.push_back(gov.problem);
  } else {
    check_governance(id, gov.text, domain, findings);
    out.governance = gov.text;
  }
  const Signed perm = verify_signed("permissions", id.permissions, pca.get(), id.permissions_ca);
  if (!perm.problem.empty()) {
    findings.push_back(perm.problem);
  } else if (cert) {
    check_permissions(id, perm.text, out.subject, domain, findings);
    out.permissions = perm.text;
  }
  return out;
}

const tinyxml2::XMLElement* child(const tinyxml2::XMLNode* e, const char* name) {
  return e ? e->FirstChildElement(name) : nullptr;
}
std::string text_of(const tinyxml2::XMLElement* e) { return e && e->GetText() ? e->GetText() : ""; }

}  // namespace

std::vector<std::string> diagnose(const Identity& id, int domain) {
  return check_all(id, domain).findings;
}

std::string endpoint_refusal(const Identity& id, int domain, const std::string& topic,
                             bool publish) {
  const Checked c = check_all(id, domain);
  std::string all;
  for (const auto& f : c.findings) all += (all.empty() ? "" : "; ") + f;
  if (!all.empty()) return all;
  tinyxml2::XMLDocument gov;
  gov.Parse(c.governance.data(), c.governance.size());
  const tinyxml2::XMLElement* domain_rule = nullptr;
  for (auto* r = child(child(child(&gov, "dds"), "domain_access_rules"), "domain_rule");
       r && !domain_rule; r = r->NextSiblingElement("domain_rule"))
    if (domains_of(r->FirstChildElement("domains")).contains(domain)) domain_rule = r;
  bool topic_rule = false;  // domain_rule is not null: check_governance() would have said so
  for (auto* t = child(child(domain_rule, "topic_access_rules"), "topic_rule"); t;
       t = t->NextSiblingElement("topic_rule")) {
    const std::string expr = text_of(t->FirstChildElement("topic_expression"));
    topic_rule = topic_rule || fnmatch(expr.c_str(), topic.c_str(), FNM_NOESCAPE) == 0 ||
                 fnmatch(topic.c_str(), expr.c_str(), FNM_NOESCAPE) == 0;
  }
  if (!topic_rule)
    return "no topic_rule of governance " + id.governance + " matches " + topic +
           " (Fast DDS refuses such topics on a secure participant)";
  tinyxml2::XMLDocument perm;
  perm.Parse(c.permissions.data(), c.permissions.size());
  const auto want = split_rdns(c.subject);
  const char* kind = publish ? "publish" : "subscribe";
  for (auto* g = child(child(child(&perm, "dds"), "permissions"), "grant"); g;
       g = g->NextSiblingElement("grant")) {
    if (split_rdns(text_of(g->FirstChildElement("subject_name"))) != want) continue;
    const auto* validity = g->FirstChildElement("validity");
    const auto from = xml_time(child(validity, "not_before")),
               to = xml_time(child(validity, "not_after"));
    const std::time_t now = std::time(nullptr);
    if (!from || !to || now < *from || now > *to) continue;  // not the grant Fast DDS uses
    std::string allowed;
    for (auto* r = g->FirstChildElement("allow_rule"); r; r = r->NextSiblingElement("allow_rule"))
      for (auto* k = r->FirstChildElement(kind); k; k = k->NextSiblingElement(kind))
        for (auto* t = child(child(k, "topics"), "topic"); t; t = t->NextSiblingElement("topic")) {
          const std::string pattern = text_of(t);
          if (fnmatch(pattern.c_str(), topic.c_str(), FNM_NOESCAPE) == 0) return "";
          allowed += (allowed.empty() ? "" : ", ") + pattern;
        }
    const char* name = g->Attribute("name");
    return std::string("grant '") + (name ? name : "?") + "' in " + id.permissions + " lets '" +
           id.name + "' " + kind + " " + (allowed.empty() ? "nothing" : "only " + allowed);
  }
  return "";
}

std::string creation_error(const std::string& participant_name, const Identity& id, int domain) {
  std::string msg =
      "cannot create participant " + participant_name + " with DDS-Security identity '" + id.name +
      "' on domain " + std::to_string(domain) + " (certificate " + id.certificate +
      ", private key " + id.private_key + ", identity CA " + id.identity_ca + ", permissions CA " +
      id.permissions_ca + ", governance " + id.governance + ", permissions " + id.permissions + ")";
  const auto findings = diagnose(id, domain);
  if (findings.empty())
    return msg +
           ": the files pass sbnav's checks (certificate valid and issued by the identity CA, key "
           "matching, documents signed by the permissions CA, a valid grant for its subject); "
           "look for a document Fast DDS cannot parse (see its governance.xsd and "
           "permissions.xsd) or a Fast DDS without DDS-Security";
  for (const auto& f : findings) msg += "\n  - " + f;
  return msg;
}

}  // namespace sbnav::runtime::dds::security
