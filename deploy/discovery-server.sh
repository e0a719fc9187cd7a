#!/usr/bin/env bash
# Runs a Fast DDS discovery server (fast-discovery-server, Debian's fastdds-tools) for the
# services' IMP_DISCOVERY_SERVER / --discovery-server, bound to one address only:
# Usage: deploy/discovery-server.sh --address ADDR [--port 11811] [--id 0] [--print-profile]
# ADDR is the address the clients name (IMP_DISCOVERY_SERVER=ADDR:PORT, the server at position
# ID of that list) and the only interface the server uses (UDP, no shared memory). Why not
# `fast-discovery-server -l ADDR` alone: with its default transports the server rewrites the
# locators of clients on its own host to 127.0.0.1, where the services (UDP on one interface
# only) do not listen, so those clients were never matched (measured: a generator on the
# server's host was seen by nobody). With the interface whitelisted the locators stay as
# announced. --print-profile prints the XML profile it would use and exits.
set -euo pipefail
address="" port=11811 id=0 print=0
while [ $# -gt 0 ]; do
  case "$1" in
    --address) address=${2:?--address needs a value}; shift ;;
    --port) port=${2:?--port needs a value}; shift ;;
    --id) id=${2:?--id needs a value}; shift ;;
    --print-profile) print=1 ;;
    -h|--help) sed -n '2,11p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "discovery-server.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done
[ -n "$address" ] || { echo "discovery-server.sh: --address is required (the IPv4 address clients name in IMP_DISCOVERY_SERVER)" >&2; exit 2; }
ipv4='^(25[0-5]|2[0-4][0-9]|1[0-9][0-9]|[1-9]?[0-9])(\.(25[0-5]|2[0-4][0-9]|1[0-9][0-9]|[1-9]?[0-9])){3}$'
[[ "$address" =~ $ipv4 ]] || { echo "discovery-server.sh: --address: expected an IPv4 address such as 10.77.0.1, got '$address'" >&2; exit 2; }
[[ "$port" =~ ^[0-9]+$ ]] && [ "$port" -ge 1 ] && [ "$port" -le 65535 ] || { echo "discovery-server.sh: --port: expected 1..65535, got '$port'" >&2; exit 2; }
[[ "$id" =~ ^[0-9]+$ ]] && [ "$id" -le 255 ] || { echo "discovery-server.sh: --id: expected 0..255 (the position in IMP_DISCOVERY_SERVER), got '$id'" >&2; exit 2; }
# The GUID prefix clients expect of the server at position ID (as ROS_DISCOVERY_SERVER).
prefix=$(printf '44.53.%02x.5f.45.50.52.4f.53.49.4d.41' "$id")
profile() {
  cat <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>imp_server_udp</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>$address</address></interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="imp_discovery_server" is_default_profile="true">
      <rtps>
        <name>imp-discovery-server</name>
        <prefix>$prefix</prefix>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports><transport_id>imp_server_udp</transport_id></userTransports>
        <builtin>
          <discovery_config><discoveryProtocol>SERVER</discoveryProtocol></discovery_config>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>$address</address><port>$port</port></udpv4></locator>
          </metatrafficUnicastLocatorList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
XML
}
if [ "$print" = 1 ]; then profile; exit 0; fi
server=$(command -v fast-discovery-server || true)
[ -n "$server" ] || { echo "discovery-server.sh: fast-discovery-server not found (Debian package fastdds-tools; deploy/setup.sh installs it)" >&2; exit 3; }
file=$(mktemp "${TMPDIR:-/tmp}/imp-discovery-server.XXXXXX.xml")
trap 'rm -f "$file"' EXIT
profile > "$file"
echo "discovery-server.sh: server $id on $address:$port (clients: IMP_DISCOVERY_SERVER=$address:$port)" >&2
# Not exec: the trap removes the profile when the server stops.
"$server" -x "$file" &
pid=$!
trap 'kill -TERM $pid 2>/dev/null; wait $pid 2>/dev/null; rm -f "$file"; exit 0' TERM INT
wait $pid
