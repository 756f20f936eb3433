// Prints every HEAVE_TRIAL of an events.lcmlog as decoded by lcm-gen --java's heave.trial_t
// (heave_lcmtypes.jar, docs/monitor.md §5): trial_index,policy_seq,reward,flags, one per line.
// A fingerprint that did not match the C++ encoder's would throw here.
import java.io.EOFException;
import lcm.logging.Log;

public class DecodeTrials {
  public static void main(String[] args) throws Exception {
    Log log = new Log(args[0], "r");
    int n = 0;
    while (true) {
      Log.Event e;
      try {
        e = log.readNext();
      } catch (EOFException end) {
        break;
      }
      if (!e.channel.equals("HEAVE_TRIAL")) continue;
      heave.trial_t t = new heave.trial_t(e.data);
      System.out.println(t.trial_index + "," + t.policy_seq + "," + t.reward + "," + t.flags);
      ++n;
    }
    System.err.println("DecodeTrials: " + n + " HEAVE_TRIAL messages decoded");
    System.exit(n > 0 ? 0 : 1);
  }
}
