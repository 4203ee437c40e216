# Workers: stateless; each opens one stream to the coordinator (mutual TLS, the worker token) and
# takes one task per core. The secret hyperlayout-worker: see coordinator.yaml.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: hyperlayout-worker
spec:
  replicas: 4
  selector: {matchLabels: {app: hyperlayout-worker}}
  template:
    metadata: {labels: {app: hyperlayout-worker}}
    spec:
      containers:
        - name: worker
          image: hyperlayout:latest
          args: ["worker", "--coordinator", "hyperlayout-coordinator:7070",
                 "--tls-ca", "/etc/hyperlayout/tls/ca.pem",
                 "--tls-cert", "/etc/hyperlayout/tls/worker.pem",
                 "--tls-key", "/etc/hyperlayout/tls/worker.key",
                 "--token-file", "/etc/hyperlayout/tls/worker.token"]
          resources: {requests: {cpu: "2", memory: 1Gi}, limits: {cpu: "2"}}
          volumeMounts: [{name: tls, mountPath: /etc/hyperlayout/tls, readOnly: true}]
      volumes:
        - {name: tls, secret: {secretName: hyperlayout-worker, defaultMode: 0400}}
