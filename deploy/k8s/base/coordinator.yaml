# The coordinator: a single replica with its journal and prior store on a persistent volume,
# serving TLS (client certificates required of workers) with tokens. Its secrets:
#   HL_CERT_NAMES=hyperlayout-coordinator scripts/dev-certs.sh certs   (or your own CA's files)
#   kubectl create secret generic hyperlayout-tls --from-file=certs/ca.pem \
#     --from-file=certs/server.pem --from-file=certs/server.key --from-file=certs/tokens
#   kubectl create secret generic hyperlayout-worker --from-file=certs/ca.pem \
#     --from-file=certs/worker.pem --from-file=certs/worker.key --from-file=certs/worker.token
# A renewed certificate in the secret is picked up without a restart (the files are watched).
#
# Priors: the store lives on the coordinator's own volume (ReadWriteOnce, and RocksDB lets one
# process open it), so it is bootstrapped by init containers of this pod, not by a Job that would
# need the same volume on another node and an ordering Kubernetes does not give: `learn
# --if-empty` learns into /data/priors on the first start and does nothing on every later one.
# The corpus it learns from is the default synthetic one, generated into a scratch volume (under
# a second, 14 MB). To learn from your own corpus (`hyperlayout import-front` writes one), mount
# it as the `corpus` volume and drop the `default-corpus` init container in an overlay. To learn
# again, scale the coordinator to 0 and run `hyperlayout learn` (without --if-empty) in a pod
# that mounts its claim, data-hyperlayout-coordinator-0: a new prior version, the jobs kept.
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: hyperlayout-coordinator
spec:
  serviceName: hyperlayout-coordinator
  replicas: 1
  selector: {matchLabels: {app: hyperlayout-coordinator}}
  template:
    metadata: {labels: {app: hyperlayout-coordinator}}
    spec:
      automountServiceAccountToken: false  # it never calls the Kubernetes API
      # The image's user (deploy/Dockerfile); fsGroup makes the volume and the secrets' files
      # readable and writable by its group.
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        fsGroupChangePolicy: OnRootMismatch
        seccompProfile: {type: RuntimeDefault}
      initContainers:
        - name: default-corpus
          image: hyperlayout
          args: ["corpus", "--rooms", "2000", "--seed", "1", "--out", "/corpus"]
          volumeMounts: [{name: corpus, mountPath: /corpus}]
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
        - name: priors-bootstrap
          image: hyperlayout
          args: ["learn", "--if-empty", "--corpus", "/corpus", "--store", "/data/priors"]
          volumeMounts:
            - {name: data, mountPath: /data}
            - {name: corpus, mountPath: /corpus, readOnly: true}
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
      containers:
        - name: coordinator
          image: hyperlayout
          args: ["coordinator", "--listen", "0.0.0.0:7070", "--state", "/data/state",
                 "--store", "/data/priors",
                 "--health-listen", "0.0.0.0:7072",
                 "--tls-cert", "/etc/hyperlayout/tls/server.pem",
                 "--tls-key", "/etc/hyperlayout/tls/server.key",
                 "--tls-client-ca", "/etc/hyperlayout/tls/ca.pem",
                 "--tokens", "/etc/hyperlayout/tls/tokens"]
          ports:
            - {containerPort: 7070, name: grpc}
            - {containerPort: 7072, name: health}
          # The kubelet's gRPC probes speak plaintext: they use the health-only port. '' is the
          # coordinator's health (NOT_SERVING while its journal cannot be written: not ready, it
          # takes no new work); 'liveness' answers while the process runs, so a full disk makes
          # it unready, never restarted. Starting recovers unfinished jobs from the journal,
          # which may take minutes for a large one.
          startupProbe: {grpc: {port: 7072, service: liveness}, periodSeconds: 2, failureThreshold: 300}
          readinessProbe: {grpc: {port: 7072}, periodSeconds: 5, failureThreshold: 2}
          livenessProbe: {grpc: {port: 7072, service: liveness}, periodSeconds: 10, failureThreshold: 3}
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
          volumeMounts:
            - {name: data, mountPath: /data}
            - {name: tls, mountPath: /etc/hyperlayout/tls, readOnly: true}
          resources: {requests: {cpu: "1", memory: 1Gi}, limits: {memory: 2Gi}}
      volumes:
        - {name: corpus, emptyDir: {sizeLimit: 256Mi}}
        # 0440: owner root, group fsGroup (the process's group) may read.
        - {name: tls, secret: {secretName: hyperlayout-tls, defaultMode: 0440}}
  volumeClaimTemplates:
    - metadata: {name: data}
      spec:
        accessModes: [ReadWriteOnce]
        resources: {requests: {storage: 10Gi}}
---
# Workers and clients reach the coordinator here. Its addresses are published while it is not
# ready too: a coordinator whose journal cannot be written still serves workers, results and
# cancels (only new work is refused), and there is no other replica to send them to.
apiVersion: v1
kind: Service
metadata:
  name: hyperlayout-coordinator
spec:
  selector: {app: hyperlayout-coordinator}
  publishNotReadyAddresses: true
  ports: [{name: grpc, port: 7070, targetPort: 7070}]
