// Prints "name fingerprint" (signed decimal) for each dualpose LCM class named on the command line,
// as the Java classes built by lcm-gen compute them: the test compares them with the C++ ones.
// Run as a single-file program: java -cp dualpose_lcm.jar:lcm.jar PrintFingerprints.java NAME...
public class PrintFingerprints {
    public static void main(String[] args) throws Exception {
        for (String name : args) {
            long fp = Class.forName("dualpose." + name).getField("LCM_FINGERPRINT").getLong(null);
            System.out.println(name + " " + fp);
        }
    }
}
