# Workers: stateless; each opens one stream to the coordinator (mutual TLS, the worker token) and
# takes one task per CPU of its limit: no --slots, the worker reads its cgroup's CPU quota. The
# secret hyperlayout-worker: see coordinator.yaml. The number of workers follows their CPU use
# (worker-hpa.yaml); a worker removed mid-task costs that task's rework, never a room.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: hyperlayout-worker
spec:
  replicas: 2
  selector: {matchLabels: {app: hyperlayout-worker}}
  template:
    metadata: {labels: {app: hyperlayout-worker}}
    spec:
      automountServiceAccountToken: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile: {type: RuntimeDefault}
      containers:
        - name: worker
          image: hyperlayout
          args: ["worker", "--coordinator", "hyperlayout-coordinator:7070",
                 "--health-listen", "0.0.0.0:7072",
                 "--tls-ca", "/etc/hyperlayout/tls/ca.pem",
                 "--tls-cert", "/etc/hyperlayout/tls/worker.pem",
                 "--tls-key", "/etc/hyperlayout/tls/worker.key",
                 "--token-file", "/etc/hyperlayout/tls/worker.token"]
          ports: [{containerPort: 7072, name: health}]
          # '' is SERVING while the worker's stream to the coordinator is up and the prior store
          # answers (not ready otherwise: a rollout waits for workers that can work); 'liveness'
          # while the process runs (a worker reconnects by itself: no restart for an outage).
          startupProbe: {grpc: {port: 7072, service: liveness}, periodSeconds: 2, failureThreshold: 30}
          readinessProbe: {grpc: {port: 7072}, periodSeconds: 5, failureThreshold: 2}
          livenessProbe: {grpc: {port: 7072, service: liveness}, periodSeconds: 10, failureThreshold: 3}
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
          # The CPU limit is the worker's slots; the request is what the autoscaler measures.
          resources: {requests: {cpu: "2", memory: 1Gi}, limits: {cpu: "2", memory: 2Gi}}
          volumeMounts: [{name: tls, mountPath: /etc/hyperlayout/tls, readOnly: true}]
      volumes:
        - {name: tls, secret: {secretName: hyperlayout-worker, defaultMode: 0440}}
