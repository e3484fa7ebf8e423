use super::*;

#[test]
fn keys_name_the_run_and_the_vehicle() {
    let run = RunId::new("r-1").unwrap();
    assert_eq!(parse(&frame(&run, 7)), Some(("r-1", 7)));
    assert_eq!(parse(&join(&run, 0)), Some(("r-1", 0)));
    assert_eq!(parse("swarm/r-1/frame/x"), None);
    assert_eq!(parse("swarm/r-1/frame/1/2"), None);
}

#[test]
fn endpoints_get_a_protocol_and_a_port() {
    assert_eq!(endpoint("10.0.0.2"), "tcp/10.0.0.2:7447");
    assert_eq!(endpoint("host:9000"), "tcp/host:9000");
    assert_eq!(endpoint("tcp/[::1]:7447"), "tcp/[::1]:7447");
    let tls = TlsIdentity {
        certificate: "gateway.pem".into(),
        private_key: "gateway.key".into(),
    };
    assert!(gateway_config("127.0.0.1:0", Path::new("users"), Some(&tls)).is_ok());
    let key = VehicleKey::from_hex("00112233445566778899aabbccddeeff").unwrap();
    let agent = agent_config("127.0.0.1", Duration::from_secs(1), 3, &key, None).unwrap();
    assert_eq!(
        agent.get_json("transport/auth/usrpwd/user").unwrap(),
        "\"vehicle-3\""
    );
}
