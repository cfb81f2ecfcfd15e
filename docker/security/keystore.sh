#!/bin/bash
# Make the SROS2 keystore of docker/compose.yaml once: a CA, one enclave per node of
# policy.xml, and each enclave's signed permissions (only the controller may publish
# cmd/fins). The permissions are for ROS_DOMAIN_ID as set when this runs (compose: 42).
#   keystore.sh [KEYSTORE [POLICY]]   (defaults: $ROS_SECURITY_KEYSTORE, the policy.xml beside this script)
set -euo pipefail
KEYSTORE=${1:-${ROS_SECURITY_KEYSTORE:?set ROS_SECURITY_KEYSTORE or give the keystore path}}
POLICY=${2:-$(dirname "$(readlink -f "$0")")/policy.xml}
if [ -f "$KEYSTORE/enclaves/auv/controller/permissions.p7s" ]; then
    echo "keystore $KEYSTORE exists; remove it to make a new one"
    exit 0
fi
ros2 security create_keystore "$KEYSTORE"
ros2 security generate_artifacts -k "$KEYSTORE" -p "$POLICY"
ros2 security list_enclaves "$KEYSTORE"
